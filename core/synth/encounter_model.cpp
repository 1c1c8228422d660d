#include "core/synth/encounter_model.hpp"

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <set>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/params/presets.hpp"
#include "core/synth/synth_clip.hpp"

namespace aw::synth {
namespace {

using nlohmann::json;
constexpr double kDeg = M_PI / 180.0;

// Strict reading of one JSON object: every key known, every value checked; messages name the
// file and the key path.
class In {
 public:
  In(const json& j, std::string source, std::string path)
      : j_(j), source_(std::move(source)), path_(std::move(path)) {
    if (!j_.is_object()) Fail("", "must be a JSON object");
  }
  [[noreturn]] void Fail(const std::string& k, const std::string& what) const {
    const std::string key = k.empty() ? (path_.empty() ? "(top level)" : path_) : Key(k);
    throw Error(ExitCode::kInputError, source_ + ": key '" + key + "': " + what);
  }
  std::string Key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool Has(const std::string& k) const { return j_.contains(k); }
  const json& At(const std::string& k) {
    used_.insert(k);
    if (!j_.contains(k)) Fail(k, "missing");
    return j_.at(k);
  }
  double Num(const std::string& k, double def, double lo, double hi) {
    used_.insert(k);
    if (!j_.contains(k)) return def;
    return CheckNum(j_.at(k), k, lo, hi);
  }
  double CheckNum(const json& v, const std::string& k, double lo, double hi) const {
    if (!v.is_number()) Fail(k, "must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi)
      Fail(k, "must be in [" + Fmt(lo) + ", " + Fmt(hi) + "], got " + v.dump());
    return x;
  }
  bool Bool(const std::string& k, bool def) {
    used_.insert(k);
    if (!j_.contains(k)) return def;
    if (!j_.at(k).is_boolean()) Fail(k, "must be true or false");
    return j_.at(k).get<bool>();
  }
  std::string Str(const std::string& k, const std::string& def) {
    used_.insert(k);
    if (!j_.contains(k)) return def;
    if (!j_.at(k).is_string()) Fail(k, "must be a string");
    return j_.at(k).get<std::string>();
  }
  // A distribution: a number or {"min", "max", "log"} within [lo, hi].
  Dist D(const std::string& k, double lo, double hi, bool required = true, Dist def = {}) {
    used_.insert(k);
    if (!j_.contains(k)) {
      if (required) Fail(k, "missing");
      return def;
    }
    const json& v = j_.at(k);
    Dist d;
    if (v.is_number()) {
      d.min = d.max = CheckNum(v, k, lo, hi);
      return d;
    }
    In o(v, source_, Key(k));
    d.min = o.CheckNum(o.At("min"), "min", lo, hi);
    d.max = o.CheckNum(o.At("max"), "max", lo, hi);
    d.log = o.Bool("log", false);
    o.Done();
    if (d.max < d.min) o.Fail("max", "must be at least min");
    if (d.log && d.min <= 0) o.Fail("min", "must be > 0 for a log-uniform distribution");
    return d;
  }
  Eigen::Vector3d Rgb(const json& v, const std::string& k) const {
    if (!v.is_array() || v.size() != 3) Fail(k, "must be an array of 3 numbers in [0, 255]");
    Eigen::Vector3d c;
    for (int i = 0; i < 3; ++i) c[i] = CheckNum(v[static_cast<size_t>(i)], k, 0, 255);
    return c;
  }
  // {"name": {"weight": w, ...item keys}, ...}: read(In&) reads each item's own keys.
  template <typename T, typename F>
  Choices<T> Pick(const std::string& k, F read) {
    const json& v = At(k);
    if (!v.is_object() || v.empty()) Fail(k, "must be a non-empty object of named choices");
    Choices<T> c;
    for (auto it = v.begin(); it != v.end(); ++it) {
      In o(it.value(), source_, Key(k) + "." + it.key());
      c.names.push_back(it.key());
      c.weights.push_back(o.Num("weight", 1.0, 0, 1e9));
      c.items.push_back(read(o));
      o.Done();
    }
    double sum = 0;
    for (double w : c.weights) sum += w;
    if (!(sum > 0)) Fail(k, "weights must not all be 0");
    return c;
  }
  In Sub(const std::string& k) { return In(At(k), source_, Key(k)); }
  void Done() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) Fail(it.key(), "unknown key");
  }
  const std::string& source() const { return source_; }

 private:
  static std::string Fmt(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", x);
    return b;
  }
  const json& j_;
  std::string source_, path_;
  std::set<std::string> used_;
};

uint64_t Mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : g_(seed) {}
  double U01() { return std::uniform_real_distribution<double>(0, 1)(g_); }
  double Draw(const Dist& d) {
    const double u = U01();
    if (d.max <= d.min) return d.min;
    if (d.log) return d.min * std::pow(d.max / d.min, u);
    return d.min + (d.max - d.min) * u;
  }
  template <typename T>
  size_t Pick(const Choices<T>& c) {
    double sum = 0;
    for (double w : c.weights) sum += w;
    double u = U01() * sum;
    for (size_t i = 0; i < c.weights.size(); ++i) {
      if (u < c.weights[i]) return i;
      u -= c.weights[i];
    }
    size_t last = 0;  // rounding: the last choice with weight
    for (size_t i = 0; i < c.weights.size(); ++i)
      if (c.weights[i] > 0) last = i;
    return last;
  }

 private:
  std::mt19937_64 g_;
};

double Round(double x, double unit) {
  return std::round(x / unit) * unit;
}

json Vec3(const Eigen::Vector3d& v, double unit) {
  return json::array({Round(v.x(), unit), Round(v.y(), unit), Round(v.z(), unit)});
}

}  // namespace

EncounterModel ParseEncounterModel(const nlohmann::json& j, const std::string& source) {
  EncounterModel m;
  m.source = source;
  In r(j, source, "");
  if (r.Num("aerowatch_encounter_model", 0, 1, 1) != 1)
    r.Fail("aerowatch_encounter_model", "missing (must be 1)");
  m.name = r.Str("name", std::filesystem::path(source).stem().string());
  r.Str("description", "");
  m.fps = r.Num("fps", m.fps, 1, 240);
  m.max_duration_s = r.Num("max_duration_s", m.max_duration_s, 0.5, 600);
  m.after_cpa_s = r.D("after_cpa_s", 0, 60);
  m.receding_duration_s = r.D("receding_duration_s", 0.5, 600);
  if (m.receding_duration_s.max > m.max_duration_s)
    r.Fail("receding_duration_s", "must not exceed max_duration_s");
  if (m.after_cpa_s.max >= m.max_duration_s)
    r.Fail("after_cpa_s", "must stay below max_duration_s");
  {
    In t = r.Sub("threat");
    m.threat_miss_m = t.Num("miss_m", m.threat_miss_m, 0, 1e5);
    t.Done();
  }
  m.closing_speed_mps = r.D("closing_speed_mps", 0, 1000);
  m.relative_climb_mps = r.D("relative_climb_mps", -100, 100);
  m.geometries = r.Pick<GeometrySpec>("geometry", [](In& o) {
    GeometrySpec g;
    g.relative_heading_deg = o.D("relative_heading_deg", -360, 360);
    g.mirror = o.Bool("mirror", false);
    g.miss_m = o.D("miss_m", 0, 1e5);
    g.receding = o.Bool("receding", false);
    g.has_closing_speed = o.Has("closing_speed_mps");
    g.closing_speed_mps = o.D("closing_speed_mps", 0, 1000, false);
    return g;
  });
  m.targets = r.Pick<TargetKind>("targets", [](In& o) {
    TargetKind t;
    t.model = o.Str("model", "");
    static const std::set<std::string> kModels = {"bwb", "fixed_wing", "helicopter", "quadrotor",
                                                  "bird"};
    if (!kModels.count(t.model))
      o.Fail("model", "must be one of bwb, fixed_wing, helicopter, quadrotor, bird");
    t.span_m = o.D("span_m", 0.05, 100);
    t.speed_mps = o.D("speed_mps", 0, 400);
    t.first_visibility_range_m = o.D("first_visibility_range_m", 1, 1e5);
    t.flap_hz = o.Num("flap_hz", t.model == "bird" ? 4.0 : 0.0, 0, 30);
    t.colors_rgb =
        o.Pick<Eigen::Vector3d>("colors", [](In& c) { return c.Rgb(c.At("rgb"), "rgb"); });
    return t;
  });
  m.sunlit = r.Pick<SunlitSide>("sunlit_side", [](In& o) {
    SunlitSide s;
    s.shade_below = o.Num("shade_below", s.shade_below, 0, 1);
    s.shade_above = o.Num("shade_above", s.shade_above, 0, 1);
    s.gain = o.Num("exposure_gain", s.gain, 0.05, 20);
    return s;
  });
  {
    In o = r.Sub("own");
    m.own_altitude_m = o.D("altitude_m", 20, 1e4);
    m.own_speed_mps = o.D("speed_mps", 1, 400);
    m.camera_pitch_deg = o.D("camera_pitch_deg", -60, 60);
    m.hfov_deg = o.D("hfov_deg", 5, 150);
    o.Done();
  }
  m.grounds = r.Pick<GroundKind>("ground", [](In& o) {
    GroundKind g;
    g.buildings = o.Num("buildings", g.buildings, 0, 1);
    g.trees = o.Num("trees", g.trees, 0, 1);
    g.roads = o.Num("roads", g.roads, 0, 1);
    g.m_per_px = o.Num("m_per_px", g.m_per_px, 0.01, 100);
    return g;
  });
  m.skies = r.Pick<SkyKind>("sky", [](In& o) {
    SkyKind s;
    s.zenith_rgb = o.Rgb(o.At("zenith_rgb"), "zenith_rgb");
    s.horizon_rgb = o.Rgb(o.At("horizon_rgb"), "horizon_rgb");
    s.clouds = o.D("clouds", 0, 1);
    return s;
  });
  m.visibility_m = r.D("visibility_m", 10, 1e6);
  {
    In c = r.Sub("camera");
    m.shake_deg = c.D("shake_deg", 0, 30);
    m.flicker_amp = c.D("flicker_amp", 0, 0.9);
    m.flicker_hz = c.D("flicker_hz", 0, 120);
    m.random_gain_amp = c.D("random_gain_amp", 0, 0.9);
    m.noise_sigma = c.D("noise_sigma", 0, 50);
    m.crf = c.D("crf", 0, 51);
    m.blur_exposure = c.D("blur_exposure", 0, 1, false, Dist{0.4, 0.4, false});
    m.blur_samples = static_cast<int>(c.Num("blur_samples", m.blur_samples, 1, 16));
    m.ground_size_px = static_cast<int>(c.Num("ground_size_px", m.ground_size_px, 256, 8192));
    if (m.ground_size_px & (m.ground_size_px - 1))
      c.Fail("ground_size_px", "must be a power of two");
    m.resolutions = c.Pick<std::pair<int, int>>("resolutions", [](In& o) {
      const int w = static_cast<int>(o.Num("width_px", 640, 64, 4096));
      const int h = static_cast<int>(o.Num("height_px", 480, 64, 4096));
      if (w % 2 || h % 2) o.Fail("width_px", "width_px and height_px must be even");
      return std::make_pair(w, h);
    });
    c.Done();
  }
  r.Done();
  return m;
}

EncounterModel LoadEncounterModel(const std::string& path) {
  const std::string text = ReadFileText(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    throw Error(ExitCode::kInputError, path + ": not valid JSON (" + what + ")");
  }
  return ParseEncounterModel(j, path);
}

std::string DefaultEncounterModelPath() {
  return (std::filesystem::path(PresetDir()).parent_path() / "encounters" / "default.json")
      .string();
}

namespace {

// The scene and camera of an encounter: every draw before the geometry, in the model's order.
struct SceneDraw {
  std::pair<int, int> res;              // width, height (px)
  double hfov = 0, pitch = 0, alt = 0;  // deg, deg, m
  const GroundKind* ground = nullptr;
  const SkyKind* sky = nullptr;
  double clouds = 0, visibility = 0;  // 0..1, m
  const SunlitSide* sun = nullptr;
  double shake[3] = {0, 0, 0};  // roll, pitch, yaw RMS (deg)
  double flicker_amp = 0, flicker_hz = 0, random_amp = 0, noise = 0;
  int crf = 0;
  double blur = 0;
};

SceneDraw DrawScene(const EncounterModel& m, Rng& rng) {
  SceneDraw d;
  d.res = m.resolutions.items[rng.Pick(m.resolutions)];
  d.hfov = rng.Draw(m.hfov_deg);
  d.pitch = rng.Draw(m.camera_pitch_deg);
  d.alt = rng.Draw(m.own_altitude_m);
  d.ground = &m.grounds.items[rng.Pick(m.grounds)];
  d.sky = &m.skies.items[rng.Pick(m.skies)];
  d.clouds = rng.Draw(d.sky->clouds);
  d.visibility = rng.Draw(m.visibility_m);
  d.sun = &m.sunlit.items[rng.Pick(m.sunlit)];
  for (double& sh : d.shake) sh = rng.Draw(m.shake_deg);
  d.flicker_amp = rng.Draw(m.flicker_amp);
  d.flicker_hz = rng.Draw(m.flicker_hz);
  d.random_amp = rng.Draw(m.random_gain_amp);
  d.noise = rng.Draw(m.noise_sigma);
  d.crf = static_cast<int>(std::lround(rng.Draw(m.crf)));
  d.blur = rng.Draw(m.blur_exposure);
  return d;
}

// The relative motion of an encounter (camera frame: x forward, y right, z up).
struct GeometryDraw {
  size_t target = 0;                                    // index into m.targets
  double v_own = 0, span = 0, duration = 0, t_cpa = 0;  // m/s, m, s, s
  Eigen::Vector3d miss_vec, v_rel;                      // m, m/s
};

// Draws the geometry of `g` until the object is in view at the clip's start and stays above the
// ground (at most 2000 draws, else an input error naming the geometry); sets e's
// relative_heading_deg, miss_m, closing_speed_mps, first_visibility_range_m and start_range_m.
GeometryDraw DrawGeometry(const EncounterModel& m, const GeometrySpec& g, const SceneDraw& sc,
                          Rng& rng, Encounter* out) {
  Encounter& e = *out;
  const double hfov = sc.hfov, pitch = sc.pitch, alt = sc.alt;
  const auto res = sc.res;
  const double half_h = 0.5 * hfov * kDeg;
  const double half_v = std::atan(std::tan(half_h) * res.second / res.first);
  const double margin = 2.0 * kDeg;

  size_t ti = 0;
  bool ok = false;
  double v_own = 0, span = 0, duration = 0, t_cpa = 0;
  Eigen::Vector3d miss_vec, v_rel;
  for (int attempt = 0; attempt < 2000 && !ok; ++attempt) {
    if (attempt % 100 == 0) ti = rng.Pick(m.targets);  // a kind that cannot fly it is replaced
    const TargetKind& t = m.targets.items[ti];
    v_own = rng.Draw(m.own_speed_mps);
    const double heading =
        rng.Draw(g.relative_heading_deg) * (g.mirror && rng.U01() < 0.5 ? -1.0 : 1.0);
    const double v_t = rng.Draw(t.speed_mps);
    const double climb = rng.Draw(m.relative_climb_mps);
    v_rel = Eigen::Vector3d(v_t * std::cos(heading * kDeg) - v_own, v_t * std::sin(heading * kDeg),
                            climb);
    const double c = v_rel.norm();
    const Dist& cb = g.has_closing_speed ? g.closing_speed_mps : m.closing_speed_mps;
    if (c < std::max(cb.min, 0.5) || c > cb.max) continue;
    const double miss = rng.Draw(g.miss_m);
    const double r_vis = rng.Draw(t.first_visibility_range_m);
    if (r_vis <= miss + 1) continue;
    // Miss vector: perpendicular to the relative velocity, at a random angle about it.
    const Eigen::Vector3d u = v_rel / c;
    Eigen::Vector3d a = std::abs(u.z()) < 0.9 ? Eigen::Vector3d(0, 0, 1) : Eigen::Vector3d(1, 0, 0);
    Eigen::Vector3d p1 = (a - u * u.dot(a)).normalized(), p2 = u.cross(p1);
    const double phi = 2 * M_PI * rng.U01();
    miss_vec = miss * (std::cos(phi) * p1 + std::sin(phi) * p2);
    const double t_full = std::sqrt(r_vis * r_vis - miss * miss) / c;  // from first visibility
    if (g.receding) {
      t_cpa = -t_full;
      duration = rng.Draw(m.receding_duration_s);
    } else {
      const double after = rng.Draw(m.after_cpa_s);
      duration = std::min(m.max_duration_s, t_full + after);
      t_cpa = duration - after < t_full ? duration - after : t_full;
    }
    // In view at the clip's start (forward, right, up -> bearing right, elevation up).
    const Eigen::Vector3d p0 = miss_vec - v_rel * t_cpa;
    if (p0.x() <= 1) continue;
    const double bearing = std::atan2(p0.y(), p0.x());
    const double elevation = std::atan2(p0.z(), std::hypot(p0.x(), p0.y()));
    if (std::abs(bearing) > half_h - margin) continue;
    if (std::abs(elevation - pitch * kDeg) > half_v - margin) continue;
    // Above the ground for the whole clip (the relative height is linear in time).
    const double z_end = (miss_vec + v_rel * (duration - t_cpa)).z();
    if (alt + std::min(p0.z(), z_end) < 15) continue;
    span = rng.Draw(t.span_m);
    e.relative_heading_deg = heading;
    e.miss_m = miss;
    e.closing_speed_mps = c;
    e.first_visibility_range_m = r_vis;
    e.start_range_m = p0.norm();
    ok = true;
  }
  if (!ok)
    throw Error(ExitCode::kInputError,
                m.source + ": geometry '" + e.geometry +
                    "': no encounter in 2000 draws puts the object in view above the ground "
                    "within the closing-speed bounds (widen the distributions)");
  if (!ok)
    throw Error(ExitCode::kInputError,
                m.source + ": geometry '" + e.geometry +
                    "': no encounter in 2000 draws puts the object in view above the ground "
                    "within the closing-speed bounds (widen the distributions)");
  return {ti, v_own, span, duration, t_cpa, miss_vec, v_rel};
}

// The scenario file of an encounter (assets/scenarios format; `color`: the target's RGB).
nlohmann::ordered_json EncounterScenarioJson(const EncounterModel& m, const Encounter& e,
                                             const SceneDraw& sc, const GeometryDraw& gd,
                                             const TargetKind& t, const Eigen::Vector3d& color,
                                             const char* name) {
  const auto res = sc.res;
  const double hfov = sc.hfov, pitch = sc.pitch, alt = sc.alt, v_own = gd.v_own;
  const double* shake = sc.shake;
  const GroundKind& ground = *sc.ground;
  const SkyKind& sky = *sc.sky;
  const SunlitSide& sun = *sc.sun;
  const double clouds = sc.clouds, visibility = sc.visibility, flicker_amp = sc.flicker_amp,
               flicker_hz = sc.flicker_hz, random_amp = sc.random_amp, noise = sc.noise,
               blur = sc.blur, span = gd.span;
  const int crf = sc.crf;
  const Eigen::Vector3d& miss_vec = gd.miss_vec;
  const Eigen::Vector3d& v_rel = gd.v_rel;
  char desc[256];
  std::snprintf(desc, sizeof desc,
                "%s %s: miss %.0f m, closing %.0f m/s, CPA at %.1f s, first seen at %.0f m (%s)",
                e.geometry.c_str(), e.target.c_str(), e.miss_m, e.closing_speed_mps, e.cpa_time_s,
                e.first_visibility_range_m, e.threat ? "threat" : "non-threat");
  nlohmann::ordered_json s;
  s["name"] = name;
  s["description"] = desc;
  s["seed"] = e.seed;
  s["width_px"] = res.first;
  s["height_px"] = res.second;
  s["fps"] = m.fps;
  s["duration_s"] = e.duration_s;
  s["camera"] = {{"hfov_deg", Round(hfov, 0.01)},
                 {"path",
                  {{"kind", "straight"},
                   {"start_m", json::array({0, 0, Round(alt, 0.1)})},
                   {"heading_deg", 0},
                   {"speed_mps", Round(v_own, 0.01)}}},
                 {"mount", {{"pitch_deg", Round(pitch, 0.01)}}},
                 {"jitter",
                  {{"roll_deg", Round(shake[0], 0.001)},
                   {"pitch_deg", Round(shake[1], 0.001)},
                   {"yaw_deg", Round(shake[2], 0.001)}}}};
  s["ground"] = {{"kind", "procedural"},        {"size_px", 2048},
                 {"m_per_px", ground.m_per_px}, {"buildings", ground.buildings},
                 {"trees", ground.trees},       {"roads", ground.roads}};
  s["sky"] = {{"zenith_rgb", Vec3(sky.zenith_rgb, 1)},
              {"horizon_rgb", Vec3(sky.horizon_rgb, 1)},
              {"clouds", Round(clouds, 0.001)},
              {"visibility_m", Round(visibility, 1)}};
  s["exposure"] = {{"gain", sun.gain},
                   {"flicker_amp", Round(flicker_amp, 0.0001)},
                   {"flicker_hz", Round(flicker_hz, 0.01)},
                   {"random_amp", Round(random_amp, 0.0001)}};
  s["imaging"] = {{"noise_sigma", Round(noise, 0.01)},
                  {"blur_exposure", Round(blur, 0.001)},
                  {"blur_samples", m.blur_samples},
                  {"crf", crf}};
  nlohmann::ordered_json obj;
  obj["id"] = 1;
  obj["model"] = t.model;
  obj["span_m"] = Round(span, 0.01);
  obj["approaching"] = e.threat;
  obj["color_rgb"] = Vec3(color, 1);
  obj["shade_below"] = sun.shade_below;
  obj["shade_above"] = sun.shade_above;
  if (t.model == "bird") obj["flap_hz"] = t.flap_hz;
  // Exact values (not rounded): the label was computed from them.
  obj["trajectory"] = {{"kind", "encounter"},
                       {"cpa_time_s", e.cpa_time_s},
                       {"cpa_offset_m", json::array({miss_vec.x(), miss_vec.y(), miss_vec.z()})},
                       {"rel_velocity_mps", json::array({v_rel.x(), v_rel.y(), v_rel.z()})}};
  s["objects"] = json::array({obj});
  return s;
}

}  // namespace

Encounter SampleEncounter(const EncounterModel& m, uint64_t seed, int index) {
  Rng rng(Mix(Mix(seed) ^ (0xE1C0ull + static_cast<uint64_t>(index))));
  Encounter e;
  e.index = index;
  e.seed = Mix(seed * 1000003ull + static_cast<uint64_t>(index)) >> 16;

  // The scene and camera are drawn first, the geometry last (redrawn until the object is in view
  // at the clip's start and stays above the ground).
  const size_t gi = rng.Pick(m.geometries);
  const GeometrySpec& g = m.geometries.items[gi];
  e.geometry = m.geometries.names[gi];
  const SceneDraw sc = DrawScene(m, rng);
  const GeometryDraw gd = DrawGeometry(m, g, sc, rng, &e);
  const size_t ti = gd.target;
  const double duration = gd.duration, t_cpa = gd.t_cpa;
  const TargetKind& t = m.targets.items[ti];
  e.target = m.targets.names[ti];
  // The frame count rounds the duration; the clip ends at frame n - 1.
  const int frames = std::max(2, static_cast<int>(std::lround(duration * m.fps)));
  e.duration_s = frames / m.fps;
  e.cpa_time_s = t_cpa;
  e.threat = e.miss_m < m.threat_miss_m && t_cpa >= 0 && t_cpa <= (frames - 1) / m.fps;
  const Eigen::Vector3d color = t.colors_rgb.items[rng.Pick(t.colors_rgb)];

  char name[32];
  std::snprintf(name, sizeof name, "enc_%04d", index);
  const nlohmann::ordered_json s = EncounterScenarioJson(m, e, sc, gd, t, color, name);
  e.scenario_json = s;
  e.scenario = ParseScenario(json::parse(s.dump()), std::string(name) + ".json");
  return e;
}

nlohmann::ordered_json EncounterJson(const Encounter& e) {
  nlohmann::ordered_json j;
  j["index"] = e.index;
  j["seed"] = e.seed;
  j["geometry"] = e.geometry;
  j["target"] = e.target;
  j["model"] = e.scenario.objects.front().model;
  j["span_m"] = e.scenario.objects.front().span_m;
  j["threat"] = e.threat;
  j["miss_m"] = Round(e.miss_m, 1e-4);
  j["cpa_time_s"] = Round(e.cpa_time_s, 1e-4);
  j["closing_speed_mps"] = Round(e.closing_speed_mps, 1e-4);
  j["relative_heading_deg"] = Round(e.relative_heading_deg, 1e-4);
  j["first_visibility_range_m"] = Round(e.first_visibility_range_m, 1e-4);
  j["start_range_m"] = Round(e.start_range_m, 1e-4);
  j["duration_s"] = e.duration_s;
  j["width_px"] = e.scenario.width_px;
  j["height_px"] = e.scenario.height_px;
  j["fps"] = e.scenario.fps;
  j["frames"] = e.scenario.frame_count();
  return j;
}

std::string EncounterTruthCsv(const Encounter& e) {
  const TrajectorySpec& tr = e.scenario.objects.front().trajectory;
  std::string out = "frame,time_s,range_m,range_rate_mps,tau_s,tca_s\n";
  const int n = e.scenario.frame_count();
  char buf[160];
  for (int i = 0; i < n; ++i) {
    const double t = i / e.scenario.fps;
    const Eigen::Vector3d p = tr.cpa_offset_m + tr.rel_velocity_mps * (t - tr.cpa_time_s);
    const double r = p.norm();
    const double rate = r > 0 ? p.dot(tr.rel_velocity_mps) / r : 0.0;
    if (rate < 0)
      std::snprintf(buf, sizeof buf, "%d,%.6f,%.4f,%.4f,%.4f,%.4f\n", i + 1, t, r, rate, -r / rate,
                    tr.cpa_time_s - t);
    else
      std::snprintf(buf, sizeof buf, "%d,%.6f,%.4f,%.4f,,%.4f\n", i + 1, t, r, rate,
                    tr.cpa_time_s - t);
    out += buf;
  }
  return out;
}

double WriteEncounter(const Encounter& e, const std::string& dir) {
  const auto t0 = std::chrono::steady_clock::now();
  SynthOptions so;
  so.out_dir = dir;
  WriteSyntheticClip(e.scenario, so);
  WriteFileAtomic(dir + "/truth.csv", EncounterTruthCsv(e));
  WriteFileAtomic(dir + "/scenario.json", e.scenario_json.dump(2) + "\n");
  // Last: its presence marks a complete encounter folder.
  WriteFileAtomic(dir + "/encounter.json", EncounterJson(e).dump(2) + "\n");
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace aw::synth
