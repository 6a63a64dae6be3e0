#include "sim/spread_garment.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "sim/cloth_world.h"
#include "sim/render.h"
#include "sim/textures.h"

namespace graspflow::sim {

namespace {

/// A sheet of cloth laid on the table and spread by hand, as the garment is cut from it: laid
/// flat 4 mm above the table (which is at z = `table_z`, the camera looking down +z), its rim
/// held and pushed in by 1.5 to 4 % along each side while it falls, so that the cloth between
/// buckles into the low wrinkles of a garment smoothed out by hand, then let go and settled.
struct LaidSheet {
  ClothMesh mesh;
  int nx = 0, ny = 0;
  double width_m = 0, length_m = 0;

  /// Where the sheet's point (u, v) (metres of the flat sheet) lies now: bilinear in its cell.
  cv::Vec3d at(double u, double v) const {
    const double fx = std::clamp(u / width_m * (nx - 1), 0.0, nx - 1.000001);
    const double fy = std::clamp(v / length_m * (ny - 1), 0.0, ny - 1.000001);
    const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
    const double a = fx - ix, b = fy - iy;
    auto p = [&](int x, int y) { return mesh.positions[static_cast<size_t>(y * nx + x)]; };
    return (1 - a) * (1 - b) * p(ix, iy) + a * (1 - b) * p(ix + 1, iy) + (1 - a) * b * p(ix, iy + 1) +
           a * b * p(ix + 1, iy + 1);
  }
};

LaidSheet lay_sheet(double width_m, double length_m, double table_z, std::mt19937_64& rng) {
  ClothWorldSettings settings;
  settings.gravity = {0, 0, 9.81};  // towards the table, away from the camera
  settings.friction = 0.6;
  ClothWorld world(settings);
  world.add_box({0, 0, table_z + 0.05}, {5, 5, 0.05});
  TowelSpec cloth;
  cloth.width_m = width_m;
  cloth.length_m = length_m;
  cloth.mass_kg = 0.2 * width_m * length_m / 0.25;  // 200 g a square metre... of a shirt's cotton, about
  cloth.bending_length_m = uniform(rng, 0.015, 0.03);
  cloth.hem = 0;  // the garment is cut from inside the sheet: the sheet's own edge is no hem
  cloth.resolution = 48;
  const double z = table_z - 0.004;
  const int c = world.add_cloth(cloth, {-width_m / 2, -length_m / 2, z}, {width_m / 2, -length_m / 2, z},
                                {-width_m / 2, length_m / 2, z}, {width_m / 2, length_m / 2, z});
  LaidSheet sheet;
  sheet.nx = world.grid_nx(c);
  sheet.ny = world.grid_ny(c);
  sheet.width_m = width_m;
  sheet.length_m = length_m;
  // A little lift here and there, so that the compressed cloth buckles up rather than staying
  // in a plane that the table holds.
  std::normal_distribution<double> lift(0, 0.1);
  for (int i = 0; i < world.nodes(c); ++i) world.set_velocity(c, i, {0, 0, -std::abs(lift(rng))});
  std::vector<int> rim;
  std::vector<cv::Vec3d> start;
  for (int iy = 0; iy < sheet.ny; ++iy)
    for (int ix = 0; ix < sheet.nx; ++ix)
      if (ix == 0 || iy == 0 || ix == sheet.nx - 1 || iy == sheet.ny - 1) {
        const int n = iy * sheet.nx + ix;
        rim.push_back(n);
        start.push_back(world.position(c, n));
        world.hold(c, n);
      }
  const double squeeze_x = uniform(rng, 0.04, 0.08), squeeze_y = uniform(rng, 0.04, 0.08);
  const double shear = uniform(rng, -0.01, 0.01);
  const int push_steps = static_cast<int>(0.4 / settings.time_step_s), settle_steps = static_cast<int>(0.5 / settings.time_step_s);
  for (int step = 1; step <= push_steps; ++step) {
    const double f = static_cast<double>(step) / push_steps;
    for (size_t k = 0; k < rim.size(); ++k) {
      const cv::Vec3d p = start[k];
      world.steer(c, rim[k], {p[0] * (1 - f * squeeze_x) + f * shear * p[1], p[1] * (1 - f * squeeze_y), p[2]});
    }
    world.step();
  }
  for (int n : rim) world.release(c, n);
  for (int step = 0; step < settle_steps; ++step) world.step();
  sheet.mesh = world.mesh(c);
  return sheet;
}

/// The garment's colour and weave as a texture over the sheet, `texels_per_m` a metre.
cv::Mat cloth_texture(cv::Size size, const cv::Vec3f& a, const cv::Vec3f& b, int weave, double period_px, double turn,
                      std::mt19937_64& rng) {
  const cv::Mat shade = smooth_noise(size, 300, rng);
  cv::Mat out(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double u = x * std::cos(turn) + y * std::sin(turn), v = -x * std::sin(turn) + y * std::cos(turn);
      bool second = false;
      if (weave == 1) second = std::fmod(u + 1e6, period_px) < period_px / 2;
      if (weave == 2)
        second = (std::fmod(u + 1e6, period_px) < period_px / 2) != (std::fmod(v + 1e6, period_px) < period_px / 2);
      const cv::Vec3f c = (second ? b : a) * static_cast<float>(1 + 0.04 * shade.at<float>(y, x));
      out.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                                          cv::saturate_cast<uchar>(c[2]));
    }
  return out;
}

}  // namespace

Result<SpreadGarmentView> render_spread_garment(const std::string& category, const SpreadGarmentCamera& camera,
                                                std::mt19937_64& rng) {
  const double usable_w = camera.size.width * (1 - 2 * camera.margin), usable_h = camera.size.height * (1 - 2 * camera.margin);
  std::optional<garment::SpreadGarment> g;
  for (int attempt = 0; attempt < 200 && !g; ++attempt) {
    Result<garment::SpreadGarment> drawn = garment::random_garment(category, rng);
    if (!drawn) return drawn.status();
    if (drawn->width_cm / camera.cm_per_px <= usable_w && drawn->height_cm / camera.cm_per_px <= usable_h) g = *drawn;
  }
  if (!g)
    return Status::error("no " + category + " of 200 drawn fits a " + std::to_string(camera.size.width) + "x" +
                         std::to_string(camera.size.height) + " view at " + std::to_string(camera.cm_per_px) +
                         " cm per pixel");
  // Placed at random where it keeps its margin.
  double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300;
  for (const cv::Point2d& p : g->shape.outline) {
    min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
  }
  const double k = 1 / camera.cm_per_px;
  const double ox = camera.size.width * camera.margin - min_x * k +
                    uniform(rng, 0, std::max(0.0, usable_w - (max_x - min_x) * k));
  const double oy = camera.size.height * camera.margin - min_y * k +
                    uniform(rng, 0, std::max(0.0, usable_h - (max_y - min_y) * k));
  SpreadGarmentView view;
  view.cm_per_px = camera.cm_per_px;
  view.truth.category = category;
  // The cloth's colour and weave.
  const cv::Vec3f a = cloth_colour(rng), b = std::bernoulli_distribution(0.5)(rng) ? cloth_colour(rng) : a * 0.72f;
  const int weave = std::uniform_int_distribution<int>(0, 2)(rng);
  view.cloth = std::string(weave == 0 ? "plain" : weave == 1 ? "stripes" : "checks");
  const double period = uniform(rng, 14, 60), turn = uniform(rng, 0, CV_PI);
  const cv::Mat table = wood(camera.size, rng);
  cv::Mat cloth;  // CV_32FC3: the garment's colour wherever it would cover the image
  if (camera.cloth_simulation) {
    // Cut from a sheet 3 cm wider all round, laid by the cloth simulation; seen by a pinhole
    // camera 2 m above the table whose scale at the table is cm_per_px.
    const double margin = 3, table_z = 2.0;
    const double width_m = (max_x - min_x + 2 * margin) / 100, length_m = (max_y - min_y + 2 * margin) / 100;
    const LaidSheet sheet = lay_sheet(width_m, length_m, table_z, rng);
    const double f = table_z * 100 / camera.cm_per_px;
    // Where the flat sheet's garment would have been drawn: its corner (min_x - margin, min_y -
    // margin) at pixel (ox + k (min_x - margin), oy + k (min_y - margin)).
    Camera lens;
    lens.size = camera.size;
    lens.focal_px = f;
    lens.cx = ox + k * (min_x - margin) + f * width_m / 2 / table_z;
    lens.cy = oy + k * (min_y - margin) + f * length_m / 2 / table_z;
    auto seen = [&](cv::Point2d p) {
      const cv::Vec3d q = sheet.at((p.x - min_x + margin) / 100, (p.y - min_y + margin) / 100);
      const cv::Point2d px = lens.project(q);
      return px;
    };
    for (const cv::Point2d& p : g->shape.landmarks) view.truth.landmarks.push_back(seen(p));
    for (const cv::Point2d& p : g->shape.outline) view.truth.outline.push_back(seen(p));
    const double texels_per_m = 100 / camera.cm_per_px;
    const cv::Mat texture =
        cloth_texture(cv::Size(static_cast<int>(width_m * texels_per_m) + 2, static_cast<int>(length_m * texels_per_m) + 2),
                      a, b, weave, period, turn, rng);
    Surface surface;
    surface.positions = &sheet.mesh.positions;
    surface.triangles = &sheet.mesh.triangles;
    surface.uv = &sheet.mesh.uv;
    surface.texture = &texture;
    surface.texels_per_m = texels_per_m;
    Lighting light;
    light.towards_light = {-0.8, -0.5, -0.7};  // low, so that the wrinkles show
    light.ambient = 0.4;
    light.diffuse = 0.75;
    const Rendering r = render({surface}, lens, light, cv::Vec3b(0, 0, 0));
    r.bgr.convertTo(cloth, CV_32FC3);
  } else {
    // Drawn flat: the outline placed as it is, wrinkles as shading bands across the cloth.
    for (const cv::Point2d& p : g->shape.landmarks) view.truth.landmarks.emplace_back(ox + p.x * k, oy + p.y * k);
    for (const cv::Point2d& p : g->shape.outline) view.truth.outline.emplace_back(ox + p.x * k, oy + p.y * k);
    const double wrinkle_period = uniform(rng, 60, 160), wrinkle_turn = uniform(rng, 0, CV_PI);
    const double wrinkle_depth = uniform(rng, 0.03, 0.09);
    const cv::Mat wrinkle_warp = smooth_noise(camera.size, 120, rng);
    cloth_texture(camera.size, a, b, weave, period, turn, rng).convertTo(cloth, CV_32FC3);
    for (int y = 0; y < camera.size.height; ++y)
      for (int x = 0; x < camera.size.width; ++x) {
        const double w = x * std::cos(wrinkle_turn) + y * std::sin(wrinkle_turn);
        cloth.at<cv::Vec3f>(y, x) *= static_cast<float>(
            1 + wrinkle_depth * std::sin(2 * CV_PI * w / wrinkle_period + 2.5 * wrinkle_warp.at<float>(y, x)));
      }
  }

  // The garment's coverage, anti-aliased at 1/16 px, and a darker rim where its edge curls down.
  std::vector<cv::Point> fixed;
  for (const cv::Point2d& p : view.truth.outline)
    fixed.emplace_back(static_cast<int>(std::lround(p.x * 16)), static_cast<int>(std::lround(p.y * 16)));
  cv::Mat cover8(camera.size, CV_8U, cv::Scalar(0));
  cv::fillPoly(cover8, std::vector<std::vector<cv::Point>>{fixed}, cv::Scalar(255), cv::LINE_AA, 4);
  cv::Mat inside, rim;
  cv::threshold(cover8, inside, 0, 255, cv::THRESH_BINARY);
  cv::distanceTransform(inside, rim, cv::DIST_L2, 3);
  cv::Mat image(camera.size, CV_32FC3);
  for (int y = 0; y < camera.size.height; ++y) {
    const uchar* c = cover8.ptr<uchar>(y);
    const float* r = rim.ptr<float>(y);
    const cv::Vec3f* t = table.ptr<cv::Vec3f>(y);
    const cv::Vec3f* l = cloth.ptr<cv::Vec3f>(y);
    cv::Vec3f* o = image.ptr<cv::Vec3f>(y);
    for (int x = 0; x < camera.size.width; ++x) {
      const float alpha = c[x] / 255.0f;
      const cv::Vec3f garment = l[x] * static_cast<float>(1 - 0.18 * std::max(0.0, 1 - r[x] / 4.0));
      o[x] = garment * alpha + t[x] * (1 - alpha);
    }
  }
  // The camera: optics and sensor noise.
  cv::GaussianBlur(image, image, cv::Size(0, 0), 0.7);
  cv::Mat noise(camera.size, CV_32FC3);
  std::normal_distribution<float> normal(0, 2.5f);
  for (int y = 0; y < noise.rows; ++y)
    for (int x = 0; x < noise.cols; ++x) noise.at<cv::Vec3f>(y, x) = cv::Vec3f(normal(rng), normal(rng), normal(rng));
  image += noise;
  image.convertTo(view.bgr, CV_8UC3);
  return view;
}

}  // namespace graspflow::sim
