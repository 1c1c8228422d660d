#include "core/synth/scenario.hpp"

#include <cmath>
#include <filesystem>
#include <set>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"

namespace aw::synth {
namespace {

using nlohmann::json;

// Reads one JSON object, remembering the key path for messages and rejecting unknown keys.
class Reader {
 public:
  Reader(const json& j, std::string source, std::string path)
      : j_(j), source_(std::move(source)), path_(std::move(path)) {
    if (!j_.is_object()) Fail(path_.empty() ? "(top level)" : path_, "must be a JSON object");
  }

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw Error(ExitCode::kInputError, source_ + ": key '" + key + "': " + what);
  }
  std::string Key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }

  bool Has(const std::string& k) const { return j_.contains(k); }

  double Num(const std::string& k, double def, double lo, double hi) {
    used_.insert(k);
    if (!j_.contains(k)) return def;
    const json& v = j_.at(k);
    if (!v.is_number()) Fail(Key(k), "must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi)
      Fail(Key(k), "must be in [" + Fmt(lo) + ", " + Fmt(hi) + "], got " + v.dump());
    return x;
  }
  int Int(const std::string& k, int def, int lo, int hi) {
    used_.insert(k);
    if (!j_.contains(k)) return def;
    const json& v = j_.at(k);
    if (!v.is_number_integer()) Fail(Key(k), "must be an integer");
    const long long x = v.get<long long>();
    if (x < lo || x > hi)
      Fail(Key(k),
           "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v.dump());
    return static_cast<int>(x);
  }
  uint64_t U64(const std::string& k, uint64_t def) {
    used_.insert(k);
    if (!j_.contains(k)) return def;
    const json& v = j_.at(k);
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0))
      Fail(Key(k), "must be a non-negative integer");
    return v.get<uint64_t>();
  }
  bool Bool(const std::string& k, bool def) {
    used_.insert(k);
    if (!j_.contains(k)) return def;
    if (!j_.at(k).is_boolean()) Fail(Key(k), "must be true or false");
    return j_.at(k).get<bool>();
  }
  std::string Str(const std::string& k, const std::string& def,
                  const std::vector<std::string>& choices = {}) {
    used_.insert(k);
    if (!j_.contains(k)) return def;
    if (!j_.at(k).is_string()) Fail(Key(k), "must be a string");
    std::string s = j_.at(k).get<std::string>();
    if (!choices.empty()) {
      bool ok = false;
      std::string list;
      for (const auto& c : choices) {
        ok = ok || c == s;
        list += (list.empty() ? "" : ", ") + c;
      }
      if (!ok) Fail(Key(k), "must be one of " + list + ", got \"" + s + "\"");
    }
    return s;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> Vec(const std::string& k, const Eigen::Matrix<double, N, 1>& def,
                                  double lo, double hi) {
    used_.insert(k);
    if (!j_.contains(k)) return def;
    const json& v = j_.at(k);
    if (!v.is_array() || v.size() != N)
      Fail(Key(k), "must be an array of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) {
      if (!v[static_cast<size_t>(i)].is_number())
        Fail(Key(k), "must be an array of " + std::to_string(N) + " numbers");
      out[i] = v[static_cast<size_t>(i)].get<double>();
      if (!std::isfinite(out[i]) || out[i] < lo || out[i] > hi)
        Fail(Key(k), "entries must be in [" + Fmt(lo) + ", " + Fmt(hi) + "], got " + v.dump());
    }
    return out;
  }
  // A nested object (empty object when absent).
  Reader Sub(const std::string& k) {
    used_.insert(k);
    static const json kEmpty = json::object();
    return Reader(j_.contains(k) ? j_.at(k) : kEmpty, source_, Key(k));
  }
  const json* Array(const std::string& k) {
    used_.insert(k);
    if (!j_.contains(k)) return nullptr;
    if (!j_.at(k).is_array()) Fail(Key(k), "must be an array");
    return &j_.at(k);
  }
  // Call after reading every known key: any other key is an error.
  void Done() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) Fail(Key(it.key()), "unknown key");
  }
  const std::string& source() const { return source_; }

 private:
  static std::string Fmt(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", x);
    return buf;
  }
  const json& j_;
  std::string source_;
  std::string path_;
  std::set<std::string> used_;
};

constexpr double kBig = 1e6;

void ReadPath(Reader r, PathSpec* p) {
  p->kind = r.Str("kind", p->kind, {"straight", "circle"});
  p->start_m = r.Vec<3>("start_m", p->start_m, -kBig, kBig);
  p->heading_deg = r.Num("heading_deg", p->heading_deg, -360, 360);
  p->speed_mps = r.Num("speed_mps", p->speed_mps, 0, 400);
  p->climb_mps = r.Num("climb_mps", p->climb_mps, -50, 50);
  p->center_m = r.Vec<2>("center_m", p->center_m, -kBig, kBig);
  p->radius_m = r.Num("radius_m", p->radius_m, 1, 1e5);
  p->altitude_m = r.Num("altitude_m", p->altitude_m, 2, 1e4);
  p->clockwise = r.Bool("clockwise", p->clockwise);
  p->phase_deg = r.Num("phase_deg", p->phase_deg, -360, 360);
  p->bank = r.Bool("bank", p->bank);
  r.Done();
  if (p->kind == "straight" && p->start_m.z() < 2)
    r.Fail(r.Key("start_m"), "altitude (third entry) must be at least 2 m above the ground");
}

void ReadTrajectory(Reader r, TrajectorySpec* t) {
  t->kind = r.Str("kind", t->kind, {"encounter", "arc", "circle", "linear", "ground"});
  t->cpa_time_s = r.Num("cpa_time_s", t->cpa_time_s, -1e4, 1e4);
  t->cpa_offset_m = r.Vec<3>("cpa_offset_m", t->cpa_offset_m, -kBig, kBig);
  t->rel_velocity_mps = r.Vec<3>("rel_velocity_mps", t->rel_velocity_mps, -1000, 1000);
  t->range_m = r.Num("range_m", t->range_m, 1, 1e5);
  t->elevation_deg = r.Num("elevation_deg", t->elevation_deg, -89, 89);
  t->bearing_deg = r.Num("bearing_deg", t->bearing_deg, -360, 360);
  t->bearing_rate_dps = r.Num("bearing_rate_dps", t->bearing_rate_dps, -360, 360);
  t->center_m = r.Vec<2>("center_m", t->center_m, -kBig, kBig);
  t->radius_m = r.Num("radius_m", t->radius_m, 1, 1e5);
  t->altitude_m = r.Num("altitude_m", t->altitude_m, 0, 1e4);
  t->speed_mps = r.Num("speed_mps", t->speed_mps, 0, 400);
  t->clockwise = r.Bool("clockwise", t->clockwise);
  t->phase_deg = r.Num("phase_deg", t->phase_deg, -360, 360);
  t->position_m = r.Vec<3>("position_m", t->position_m, -kBig, kBig);
  t->velocity_mps = r.Vec<3>("velocity_mps", t->velocity_mps, -1000, 1000);
  t->start_m = r.Vec<2>("start_m", t->start_m, -kBig, kBig);
  t->heading_deg = r.Num("heading_deg", t->heading_deg, -360, 360);
  r.Done();
}

}  // namespace

int Scenario::frame_count() const {
  return std::max(1, static_cast<int>(std::lround(duration_s * fps)));
}

ObjectClass DefaultClassOfModel(const std::string& model) {
  if (model == "bird") return ObjectClass::kBird;
  if (model == "car") return ObjectClass::kGroundVehicle;
  if (model == "helicopter") return ObjectClass::kHelicopter;
  if (model == "quadrotor") return ObjectClass::kDrone;
  return ObjectClass::kAirplane;
}

Scenario ParseScenario(const nlohmann::json& j, const std::string& source) {
  Scenario s;
  s.source = source;
  Reader r(j, source, "");
  s.name = r.Str("name", std::filesystem::path(source).stem().string());
  s.description = r.Str("description", "");
  s.seed = r.U64("seed", s.seed);
  s.width_px = r.Int("width_px", s.width_px, 64, 4096);
  s.height_px = r.Int("height_px", s.height_px, 64, 4096);
  if (s.width_px % 2 || s.height_px % 2)
    r.Fail("width_px", "width_px and height_px must be even (H.264 4:2:0)");
  s.fps = r.Num("fps", s.fps, 1, 240);
  s.duration_s = r.Num("duration_s", s.duration_s, 0.05, 600);

  {
    Reader c = r.Sub("camera");
    s.camera.hfov_deg = c.Num("hfov_deg", s.camera.hfov_deg, 5, 150);
    ReadPath(c.Sub("path"), &s.camera.path);
    Reader m = c.Sub("mount");
    s.camera.mount.pitch_deg = m.Num("pitch_deg", s.camera.mount.pitch_deg, -90, 90);
    if (m.Has("sky_fraction")) {
      if (m.Has("pitch_deg"))
        m.Fail(m.Key("sky_fraction"), "give either pitch_deg or sky_fraction, not both");
      // The horizon of a level camera at image row sky_fraction * height.
      const double frac = m.Num("sky_fraction", 0.3, 0.0, 1.0);
      const double fx = 0.5 * s.width_px / std::tan(0.5 * s.camera.hfov_deg * M_PI / 180.0);
      const double cy = 0.5 * (s.height_px - 1);
      s.camera.mount.pitch_deg = std::atan((frac * s.height_px - cy) / fx) * 180.0 / M_PI;
    }
    s.camera.mount.yaw_deg = m.Num("yaw_deg", s.camera.mount.yaw_deg, -180, 180);
    s.camera.mount.roll_deg = m.Num("roll_deg", s.camera.mount.roll_deg, -180, 180);
    m.Done();
    Reader jt = c.Sub("jitter");
    s.camera.jitter.roll_deg = jt.Num("roll_deg", 0, 0, 30);
    s.camera.jitter.pitch_deg = jt.Num("pitch_deg", 0, 0, 30);
    s.camera.jitter.yaw_deg = jt.Num("yaw_deg", 0, 0, 30);
    s.camera.jitter.min_hz = jt.Num("min_hz", s.camera.jitter.min_hz, 0.01, 100);
    s.camera.jitter.max_hz = jt.Num("max_hz", s.camera.jitter.max_hz, 0.01, 100);
    if (s.camera.jitter.max_hz < s.camera.jitter.min_hz)
      jt.Fail(jt.Key("max_hz"), "must be at least min_hz");
    jt.Done();
    c.Done();
  }
  {
    Reader g = r.Sub("ground");
    s.ground.kind = g.Str("kind", s.ground.kind, {"procedural", "photo"});
    s.ground.photo_path = g.Str("photo_path", "");
    s.ground.size_px = g.Int("size_px", s.ground.size_px, 256, 8192);
    if (s.ground.size_px & (s.ground.size_px - 1))
      g.Fail(g.Key("size_px"), "must be a power of two");
    s.ground.m_per_px = g.Num("m_per_px", s.ground.m_per_px, 0.01, 100);
    s.ground.buildings = g.Num("buildings", s.ground.buildings, 0, 1);
    s.ground.trees = g.Num("trees", s.ground.trees, 0, 1);
    s.ground.roads = g.Num("roads", s.ground.roads, 0, 1);
    g.Done();
    if (s.ground.kind == "photo") {
      if (s.ground.photo_path.empty())
        g.Fail(g.Key("photo_path"), "required when kind is \"photo\"");
      if (!std::filesystem::path(s.ground.photo_path).is_absolute())
        s.ground.photo_path =
            (std::filesystem::path(source).parent_path() / s.ground.photo_path).string();
    }
  }
  {
    Reader k = r.Sub("sky");
    s.sky.zenith_rgb = k.Vec<3>("zenith_rgb", s.sky.zenith_rgb, 0, 255);
    s.sky.horizon_rgb = k.Vec<3>("horizon_rgb", s.sky.horizon_rgb, 0, 255);
    s.sky.clouds = k.Num("clouds", s.sky.clouds, 0, 1);
    s.sky.cloud_altitude_m = k.Num("cloud_altitude_m", s.sky.cloud_altitude_m, 10, 2e4);
    s.sky.visibility_m = k.Num("visibility_m", s.sky.visibility_m, 10, 1e6);
    k.Done();
  }
  {
    Reader e = r.Sub("exposure");
    ExposureSpec& x = s.exposure;
    x.gain = e.Num("gain", x.gain, 0.05, 20);
    x.offset = e.Num("offset", x.offset, -255, 255);
    x.drift_per_s = e.Num("drift_per_s", x.drift_per_s, -0.5, 0.5);
    x.flicker_amp = e.Num("flicker_amp", x.flicker_amp, 0, 0.9);
    x.flicker_hz = e.Num("flicker_hz", x.flicker_hz, 0, 120);
    x.random_amp = e.Num("random_amp", x.random_amp, 0, 0.9);
    if (const json* steps = e.Array("steps")) {
      for (size_t i = 0; i < steps->size(); ++i) {
        Reader st((*steps)[i], source, e.Key("steps") + "[" + std::to_string(i) + "]");
        ExposureStep step;
        step.time_s = st.Num("time_s", 0, 0, 1e4);
        step.gain = st.Num("gain", 1, 0.05, 20);
        step.offset = st.Num("offset", 0, -255, 255);
        st.Done();
        x.steps.push_back(step);
      }
    }
    e.Done();
  }
  {
    Reader m = r.Sub("imaging");
    s.imaging.noise_sigma = m.Num("noise_sigma", s.imaging.noise_sigma, 0, 50);
    s.imaging.blur_exposure = m.Num("blur_exposure", s.imaging.blur_exposure, 0, 1);
    s.imaging.blur_samples = m.Int("blur_samples", s.imaging.blur_samples, 1, 16);
    s.imaging.crf = m.Int("crf", s.imaging.crf, 0, 51);
    m.Done();
  }
  if (const json* objs = r.Array("objects")) {
    std::set<int> ids;
    for (size_t i = 0; i < objs->size(); ++i) {
      Reader o((*objs)[i], source, "objects[" + std::to_string(i) + "]");
      ObjectSpec ob;
      ob.id = o.Int("id", static_cast<int>(i) + 1, 1, 1000000);
      if (!ids.insert(ob.id).second) o.Fail(o.Key("id"), "duplicate object id");
      ob.model =
          o.Str("model", ob.model, {"bwb", "fixed_wing", "helicopter", "quadrotor", "bird", "car"});
      ob.cls = DefaultClassOfModel(ob.model);
      ob.cls = static_cast<ObjectClass>(o.Int("class", static_cast<int>(ob.cls), 1, 5));
      ob.span_m =
          o.Num("span_m", ob.model == "car" ? 4.5 : (ob.model == "bird" ? 1.0 : 2.0), 0.05, 100);
      ob.approaching = o.Bool("approaching", false);
      Eigen::Vector3d def_col = ob.model == "bird"  ? Eigen::Vector3d(55, 45, 40)
                                : ob.model == "car" ? Eigen::Vector3d(170, 30, 30)
                                : ob.model == "bwb" ? Eigen::Vector3d(215, 215, 220)
                                                    : Eigen::Vector3d(235, 235, 235);
      ob.color_rgb = o.Vec<3>("color_rgb", def_col, 0, 255);
      ob.flap_hz = o.Num("flap_hz", ob.model == "bird" ? 4.0 : 0.0, 0, 30);
      ob.flap_deg = o.Num("flap_deg", ob.model == "bird" ? 35.0 : 0.0, 0, 80);
      ob.shade_below = o.Num("shade_below", ob.shade_below, 0, 1);
      ob.shade_above = o.Num("shade_above", ob.shade_above, 0, 1);
      ReadTrajectory(o.Sub("trajectory"), &ob.trajectory);
      if (ob.model == "car" && ob.trajectory.kind != "ground")
        o.Fail(o.Key("trajectory.kind"), "a car must drive on the ground (kind \"ground\")");
      if (ob.model != "car" && ob.trajectory.kind == "ground")
        o.Fail(o.Key("trajectory.kind"), "\"ground\" is for the car model only");
      o.Done();
      s.objects.push_back(ob);
    }
  }
  r.Done();
  return s;
}

Scenario LoadScenario(const std::string& path) {
  const std::string text = ReadFileText(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    throw Error(ExitCode::kInputError, path + ": not valid JSON (" + what + ")");
  }
  return ParseScenario(j, path);
}

}  // namespace aw::synth
