// PNG output shared by the plots and the renders (libpng directly: cairo's own writer uses zlib's
// default level, which made the PNGs cost about as much as drawing them; level 3 with the Sub
// filter writes them about 3 to 4 times faster for about 15 % larger files; docs/pictures.md).
#pragma once

#include <cstdint>
#include <filesystem>

namespace hexo::detail {

/// Writes rows of 32-bit pixels 0x00RRGGBB (cairo's RGB24 layout), `stride` bytes apart, as an RGB PNG.
/// Throws std::runtime_error naming the file.
void writePngRgb24(const std::filesystem::path& file, const unsigned char* data, int width, int height, int stride);

}  // namespace hexo::detail
