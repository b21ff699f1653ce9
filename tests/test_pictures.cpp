// Pictures: plot ticks, PNG/SVG/GIF files that other readers accept, offscreen renders of the
// default model (size, not blank, both body colours), and a small golden render.
#include <hexo/gait.hpp>
#include <hexo/plot.hpp>
#include <hexo/render.hpp>
#include <hexo/system.hpp>

#include <catch2/catch.hpp>
#include <gif_lib.h>
#include <png.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace hexo;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "hexo_test_pictures";
  fs::create_directories(dir);
  return dir / name;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Reads a PNG with libpng (an independent reader: the writer is ours) into 8-bit RGB.
render::Image readPng(const fs::path& file) {
  render::Image img;
  png_image pi{};
  pi.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&pi, file.c_str())) return img;
  pi.format = PNG_FORMAT_RGB;
  img.width = static_cast<int>(pi.width), img.height = static_cast<int>(pi.height);
  img.rgb.resize(PNG_IMAGE_SIZE(pi));
  if (!png_image_finish_read(&pi, nullptr, img.rgb.data(), 0, nullptr)) img = {};
  return img;
}

/// Pixels within `tol` (per channel, 0-255) of a colour, or of any shade of it between 0.7 and 1.1 times it.
size_t countShades(const render::Image& img, const plot::Color& c, double tol) {
  size_t n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = img.at(x, y);
      for (double f : {0.7, 0.8, 0.9, 1.0, 1.1}) {
        if (std::abs(p[0] - 255 * c.r * f) < tol && std::abs(p[1] - 255 * c.g * f) < tol && std::abs(p[2] - 255 * c.b * f) < tol) {
          ++n;
          break;
        }
      }
    }
  return n;
}

/// Sample k of the default gait's kinematics, as a pose.
render::Pose defaultPose(const System& sys, const GaitKinematics& kin, size_t k) {
  render::Pose p;
  p.q_h = kin.q_h.row(static_cast<Eigen::Index>(k)).transpose();
  p.q_e = kin.q_e.row(static_cast<Eigen::Index>(k)).transpose();
  p.contact = {kin.support[k].contact[0], kin.support[k].contact[1], kin.support[k].contact[0], kin.support[k].contact[1]};
  p.grf[0] = {Vec2<double>(50, 700), p.q_h[kBaseX], true};
  for (size_t i = 0; i < sys.straps.size(); ++i) p.straps.push_back(Vec2<double>(10.0 * static_cast<double>(i), 0));
  return p;
}

/// A pose written out (not from the gait pipeline, so that the golden image guards the renderer
/// only): base at x = 0, hip axis 0.86 m up, right leg forward, left leg back and bent; the exo 10 ms
/// behind (here: the same angles), a strap force on each strap, the right foot loaded, the replay's
/// pose (ghost) a few degrees off.
render::Pose fixedPose(const System& sys, double hip_r) {
  render::Pose p;
  p.q_h = VecX<double>(kNumCoords);
  p.q_h << 0.0, 0.86, 0.05, hip_r, -0.15, 0.05, -0.25, -0.55, -0.1;
  p.q_e = p.q_h;
  p.ghost_h = p.q_h, p.ghost_e = p.q_e;
  p.ghost_h[kKneeL] -= 0.1, p.ghost_e[kKneeL] -= 0.1;
  p.contact = {true, false, true, false};
  p.grf[0] = {Vec2<double>(60, 650), 0.1, true};
  p.grf[2] = {Vec2<double>(10, 110), 0.12, true};
  for (size_t i = 0; i < sys.straps.size(); ++i) p.straps.push_back(Vec2<double>(12.0 * static_cast<double>(i), 5));
  return p;
}

}  // namespace

TEST_CASE("plot ticks are 1, 2 or 5 times a power of ten and cover the range") {
  auto near = [](const std::vector<double>& got, const std::vector<double>& want) {
    if (got.size() != want.size()) return false;
    for (size_t i = 0; i < got.size(); ++i)
      if (std::abs(got[i] - want[i]) > 1e-12) return false;
    return true;
  };
  CHECK(near(plot::niceTicks(0, 10, 5), {0, 2, 4, 6, 8, 10}));
  CHECK(near(plot::niceTicks(-0.3, 0.45, 4), {-0.2, 0, 0.2, 0.4}));  // 0.5 apart gives one tick: falls back to 0.2
  const std::vector<double> t = plot::niceTicks(-212.6, 290.2, 6);
  REQUIRE(t.size() >= 3);
  CHECK(t.front() == Approx(-200));
  CHECK(t.back() == Approx(200));
  CHECK(t[1] - t[0] == Approx(100));
  CHECK(plot::niceTicks(1, 1, 5).empty());
}

TEST_CASE("a plot is written as a PNG that libpng reads and as an SVG") {
  plot::Figure fig("test figure", 2, 1, 480, 360);
  std::vector<double> x, y;
  for (int i = 0; i <= 100; ++i) x.push_back(0.01 * i), y.push_back(std::sin(6.28 * 0.01 * i));
  fig.at(0, 0).line("sine", x, y, plot::colors::human).span(0.2, 0.4, "shaded").band(-0.5, 0.5, "band").hline(0.8, "limit");
  fig.at(0, 0).ylabel = "value (N)";
  fig.at(1, 0).line("cosine", x, y, plot::colors::exo, plot::Dash::Dashed);
  fig.at(1, 0).y2_factor = 0.5;
  const fs::path png = scratch("plot.png"), svg = scratch("plot.svg");
  plot::save(fig, png);
  plot::save(fig, svg);
  const render::Image img = readPng(png);
  CHECK(img.width == 480);
  CHECK(img.height == 360);
  CHECK(countShades(img, plot::colors::human, 30) > 100);  // the line is drawn in its colour
  CHECK(countShades(img, plot::colors::exo, 30) > 50);
  const std::string s = slurp(svg);
  CHECK(s.rfind("<?xml", 0) == 0);
  CHECK(s.find("<svg") != std::string::npos);
  CHECK(s.find("</svg>") != std::string::npos);
  CHECK_THROWS_WITH(plot::save(fig, scratch("plot.bmp")), Catch::Contains("expected .png or .svg"));
  plot::Figure wrong("wrong", 2, 2);
  wrong.axes.pop_back();
  CHECK_THROWS_WITH(plot::save(wrong, scratch("wrong.png")), Catch::Contains("rows x cols"));
}

TEST_CASE("a render of the default model has its size, is not blank, and shows both body colours") {
  const System sys = loadSystem(HEXO_TEST_MODEL);
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(100));
  render::Renderer ren(sys);
  const render::Image img = ren.frame(defaultPose(sys, kin, 0), 960, 540);
  REQUIRE(img.width == 960);
  REQUIRE(img.height == 540);
  REQUIRE(img.rgb.size() == 960u * 540u * 3u);
  // not blank: many distinct colours, and the picture's centre column holds the bodies (not background)
  std::vector<bool> seen(1 << 15, false);
  size_t distinct = 0;
  for (size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    const size_t key = static_cast<size_t>(img.rgb[i] >> 3) << 10 | static_cast<size_t>(img.rgb[i + 1] >> 3) << 5 | (img.rgb[i + 2] >> 3);
    if (!seen[key]) seen[key] = true, ++distinct;
  }
  CHECK(distinct > 100);
  const size_t human = countShades(img, plot::colors::human, 28), exo = countShades(img, plot::colors::exo, 28);
  INFO("wearer-coloured pixels " << human << ", exo-coloured " << exo);
  CHECK(human > 8000);  // the torso alone is about 0.22 m x 0.69 m = 59 x 186 px at 270 px/m (its shaded edges count less)
  CHECK(exo > 1500);
  // supersampling smooths edges: more distinct colours than the same frame rendered without it
  const render::Image aliased = ren.frame(defaultPose(sys, kin, 0), 960, 540, 1);
  std::vector<bool> seen1(1 << 15, false);
  size_t distinct1 = 0;
  for (size_t i = 0; i + 2 < aliased.rgb.size(); i += 3) {
    const size_t key = static_cast<size_t>(aliased.rgb[i] >> 3) << 10 | static_cast<size_t>(aliased.rgb[i + 1] >> 3) << 5 | (aliased.rgb[i + 2] >> 3);
    if (!seen1[key]) seen1[key] = true, ++distinct1;
  }
  CHECK(distinct > distinct1);
  // a strip of 4 panels
  const render::Image strip = ren.strip({defaultPose(sys, kin, 0), defaultPose(sys, kin, 25), defaultPose(sys, kin, 50), defaultPose(sys, kin, 75)},
                                        "strip", 120, 200);
  CHECK(strip.width == 480);
  CHECK(strip.height == 200 + 52);
  CHECK(countShades(strip, plot::colors::human, 28) > 4 * 1000);
}

TEST_CASE("the animated GIF has every frame, as giflib reads it") {
  const System sys = loadSystem(HEXO_TEST_MODEL);
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(100));
  render::Renderer ren(sys);
  std::vector<render::Image> frames;
  for (size_t k : {0u, 20u, 40u, 60u, 80u}) frames.push_back(ren.frame(defaultPose(sys, kin, k), 240, 135));
  const fs::path gif = scratch("cycle.gif");
  render::writeGif(frames, gif, 0.05);
  int err = 0;
  GifFileType* g = DGifOpenFileName(gif.c_str(), &err);
  REQUIRE(g != nullptr);
  REQUIRE(DGifSlurp(g) == GIF_OK);
  CHECK(g->SWidth == 240);
  CHECK(g->SHeight == 135);
  CHECK(g->ImageCount == 5);
  GraphicsControlBlock gcb{};
  REQUIRE(DGifSavedExtensionToGCB(g, 0, &gcb) == GIF_OK);
  CHECK(gcb.DelayTime == 5);  // hundredths of a second
  DGifCloseFile(g, &err);
  CHECK_THROWS(render::writeGif({}, gif, 0.05));
}

// The golden image guards against regressions in the renders (it was made by this code when the
// pictures looked right, viewed by eye: tests/data/golden_frame.png), of a pose written out here, so
// that changes to the gait pipeline do not move it. Regenerate it, after a change
// meant to alter the pictures, with HEXO_UPDATE_GOLDEN=1 ./build/tests/hexo_tests "[golden]".
TEST_CASE("a small render matches the golden image within a tolerance", "[golden]") {
  const System sys = loadSystem(HEXO_TEST_MODEL);
  render::Renderer ren(sys);
  render::Pose pose = fixedPose(sys, 0.35);
  pose.caption = "golden";
  const render::Image img = ren.frame(pose, 240, 135);
  const fs::path golden = fs::path(HEXO_TEST_DATA_DIR) / "golden_frame.png";
  if (std::getenv("HEXO_UPDATE_GOLDEN")) render::writePng(img, golden);
  const render::Image ref = readPng(golden);
  REQUIRE(ref.width == img.width);
  REQUIRE(ref.height == img.height);
  // tolerance: a different llvmpipe build may round edges and shading differently by a few levels;
  // a moved or recoloured body changes thousands of pixels by far more
  double sum = 0;
  size_t far = 0;
  for (size_t i = 0; i < img.rgb.size(); ++i) {
    const int d = std::abs(int(img.rgb[i]) - int(ref.rgb[i]));
    sum += d;
    if (d > 48) ++far;
  }
  const double mean = sum / static_cast<double>(img.rgb.size());
  INFO("mean difference " << mean << " levels, " << far << " channel values off by more than 48");
  CHECK(mean < 1.5);
  CHECK(far < img.rgb.size() / 200);
  // the check can fail: the right hip 0.35 rad further back is far from the golden picture
  const render::Image other = ren.frame(fixedPose(sys, 0.0), 240, 135);
  double sum2 = 0;
  for (size_t i = 0; i < other.rgb.size(); ++i) sum2 += std::abs(int(other.rgb[i]) - int(ref.rgb[i]));
  CHECK(sum2 / static_cast<double>(other.rgb.size()) > 1.5);
}
