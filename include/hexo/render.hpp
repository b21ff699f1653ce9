// Offscreen pictures of the walking models: OSMesa (software OpenGL, no display, no GPU) draws the
// shaded bodies, cairo draws the marks over them (joints, straps, contacts, ground reactions) and
// the caption. Side view from the wearer's right (+z toward the camera), orthographic, x forward,
// y up; the far (left) side is drawn first and paler, then the exo over the wearer on each side.
//
// Anti-aliasing: the bodies are rendered at `supersample` times the size in each direction and
// box-filtered down; cairo's marks are anti-aliased by cairo.
#pragma once

#include <hexo/planar.hpp>
#include <hexo/system.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace hexo::render {

/// An 8-bit RGB picture, top row first.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // (height x width x 3)
  const std::uint8_t* at(int x, int y) const { return &rgb[3 * (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x))]; }
};

/// A foot's ground reaction: force on the foot (world, N) at its centre of pressure (x, on y = 0).
struct Reaction {
  Vec2<double> F = Vec2<double>::Zero();
  double cop_x = 0;
  bool loaded = false;
};

/// What one picture shows.
struct Pose {
  VecX<double> q_h, q_e;              // the 9 coordinates of each model (gait.hpp's layout)
  std::vector<Vec2<double>> straps;   // per System::straps: force on the exo (N); empty: straps drawn grey
  std::array<Reaction, 4> grf{};      // human right, left, exo right, left
  std::array<bool, 4> contact{};      // the same feet: loaded (their contact points are filled)
  std::string caption;                // one line under the picture (frames) or over the panel (strips)
  // a second pose of the same bodies drawn as outlines over the first (hexo verify: the replay over the reference)
  VecX<double> ghost_h, ghost_e;      // empty: none
};

struct Style {
  double strap_force_max = 100;   // N: a strap with this force or more is drawn full red (0 N: green)
  double newtons_per_metre = 1000;  // ground-reaction arrows: this force is 1 m long
  double height_m = 2.1;          // the world height the picture shows (the ground a little above its bottom)
};

/// An OSMesa context for pictures of one System (one per thread; not copyable).
class Renderer {
 public:
  /// Throws std::runtime_error when OSMesa cannot create a context.
  Renderer(const System& sys, Style style = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// One side view, width x height pixels, centred on the wearer's base, with the caption under it.
  Image frame(const Pose& pose, int width = 960, int height = 540, int supersample = 2);
  /// Panels of `panel_width` x `panel_height` side by side, one per pose, each captioned above, a
  /// title line over all of them.
  Image strip(const std::vector<Pose>& poses, const std::string& title, int panel_width = 200, int panel_height = 360,
              int supersample = 2);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes a PNG (cairo). Throws std::runtime_error naming the file.
void writePng(const Image& img, const std::filesystem::path& file);
/// Writes an animated GIF (giflib), looping, `frame_s` seconds per frame, one 256-colour palette for
/// all frames (a colour cube with greys and the two model colours). Throws std::runtime_error.
void writeGif(const std::vector<Image>& frames, const std::filesystem::path& file, double frame_s);

}  // namespace hexo::render
