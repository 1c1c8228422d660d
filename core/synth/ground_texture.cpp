#include "core/synth/ground_texture.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "core/common/error.hpp"

namespace aw::synth {
namespace {

using Poly = std::vector<cv::Point2d>;

// Tileable value noise in about [-1, 1]: a random cells x cells grid, cubic-interpolated.
cv::Mat TileNoise(int size, int cells, std::mt19937_64& rng) {
  cv::Mat grid(cells, cells, CV_32F);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (int y = 0; y < cells; ++y)
    for (int x = 0; x < cells; ++x) grid.at<float>(y, x) = u(rng);
  const int pad = 2;
  cv::Mat padded;
  cv::copyMakeBorder(grid, padded, pad, pad, pad, pad, cv::BORDER_WRAP);
  const int k = size / cells;
  cv::Mat big;
  cv::resize(padded, big, cv::Size((cells + 2 * pad) * k, (cells + 2 * pad) * k), 0, 0,
             cv::INTER_CUBIC);
  return big(cv::Rect(pad * k, pad * k, size, size)).clone();
}

cv::Scalar Bgr(double r, double g, double b) {
  return cv::Scalar(b, g, r);
}

double PolyArea(const Poly& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const auto& p0 = p[i];
    const auto& p1 = p[(i + 1) % p.size()];
    a += p0.x * p1.y - p1.x * p0.y;
  }
  return std::abs(a) * 0.5;
}

cv::Point2d Centroid(const Poly& p) {
  cv::Point2d c(0, 0);
  for (const auto& q : p) c += q;
  return c * (1.0 / static_cast<double>(p.size()));
}

// Splits a convex polygon by the line through `o` with direction `d`.
void SplitPoly(const Poly& p, cv::Point2d o, cv::Point2d d, Poly* left, Poly* right,
               std::vector<cv::Point2d>* cut) {
  const cv::Point2d n(-d.y, d.x);
  auto side = [&](const cv::Point2d& q) { return (q - o).dot(n); };
  for (size_t i = 0; i < p.size(); ++i) {
    const cv::Point2d a = p[i], b = p[(i + 1) % p.size()];
    const double sa = side(a), sb = side(b);
    if (sa >= 0) left->push_back(a);
    if (sa < 0) right->push_back(a);
    if ((sa >= 0) != (sb >= 0)) {
      const cv::Point2d x = a + (b - a) * (sa / (sa - sb));
      left->push_back(x);
      right->push_back(x);
      cut->push_back(x);
    }
  }
}

struct Segment {
  cv::Point2d a, b;
  int level;
};

struct Field {
  Poly poly;
  int type;  // see kTypes below
  cv::Vec3f bgr;
  float stripe_amp, stripe_period, stripe_cos, stripe_sin, noise_amp;
};

enum FieldType { kCrop, kWheat, kSoil, kMeadow, kForest, kVillage, kOrchard, kTypeCount };

void Subdivide(const Poly& p, int level, double min_area, std::mt19937_64& rng,
               std::vector<Poly>* out, std::vector<Segment>* segs) {
  std::uniform_real_distribution<double> u01(0, 1);
  const double area = PolyArea(p);
  if (p.size() < 3 || (level >= 2 && area < min_area * (0.6 + 0.8 * u01(rng)))) {
    out->push_back(p);
    return;
  }
  // Cut across the longer extent of the polygon's bounding box, slightly slanted.
  double minx = 1e18, maxx = -1e18, miny = 1e18, maxy = -1e18;
  for (const auto& q : p) {
    minx = std::min(minx, q.x), maxx = std::max(maxx, q.x);
    miny = std::min(miny, q.y), maxy = std::max(maxy, q.y);
  }
  const bool vertical_cut = (maxx - minx) > (maxy - miny);
  const double slant = (u01(rng) - 0.5) * (level < 1 ? 0.15 : 0.5);
  cv::Point2d d = vertical_cut ? cv::Point2d(std::sin(slant), std::cos(slant))
                               : cv::Point2d(std::cos(slant), std::sin(slant));
  const double f = 0.3 + 0.4 * u01(rng);
  const cv::Point2d o(minx + (maxx - minx) * (vertical_cut ? f : 0.5),
                      miny + (maxy - miny) * (vertical_cut ? 0.5 : f));
  Poly l, r;
  std::vector<cv::Point2d> cut;
  SplitPoly(p, o, d, &l, &r, &cut);
  if (l.size() < 3 || r.size() < 3 || cut.size() != 2) {
    out->push_back(p);
    return;
  }
  segs->push_back({cut[0], cut[1], level});
  Subdivide(l, level + 1, min_area, rng, out, segs);
  Subdivide(r, level + 1, min_area, rng, out, segs);
}

// Draws with wrap-around: at the 9 offsets of the tile that can touch the image.
template <typename F>
void Wrapped(int size, cv::Point2d lo, cv::Point2d hi, F draw) {
  for (int oy = -1; oy <= 1; ++oy)
    for (int ox = -1; ox <= 1; ++ox) {
      const cv::Point2d off(ox * size, oy * size);
      if (hi.x + off.x < 0 || lo.x + off.x > size || hi.y + off.y < 0 || lo.y + off.y > size)
        continue;
      draw(off);
    }
}

constexpr int kShift = 4;  // sub-pixel bits for drawing
cv::Point Fix(cv::Point2d p) {
  return cv::Point(static_cast<int>(std::lround(p.x * (1 << kShift))),
                   static_cast<int>(std::lround(p.y * (1 << kShift))));
}

void Disc(cv::Mat& img, cv::Point2d c, double r, const cv::Scalar& col) {
  const int size = img.cols;
  Wrapped(size, c - cv::Point2d(r, r), c + cv::Point2d(r, r), [&](cv::Point2d off) {
    cv::circle(img, Fix(c + off), static_cast<int>(std::lround(r * (1 << kShift))), col, cv::FILLED,
               cv::LINE_AA, kShift);
  });
}

void Quad(cv::Mat& img, const cv::Point2d* q, int n, const cv::Scalar& col) {
  cv::Point2d lo(1e18, 1e18), hi(-1e18, -1e18);
  for (int i = 0; i < n; ++i) {
    lo.x = std::min(lo.x, q[i].x), lo.y = std::min(lo.y, q[i].y);
    hi.x = std::max(hi.x, q[i].x), hi.y = std::max(hi.y, q[i].y);
  }
  Wrapped(img.cols, lo, hi, [&](cv::Point2d off) {
    cv::Point pts[8];
    for (int i = 0; i < n; ++i) pts[i] = Fix(q[i] + off);
    cv::fillConvexPoly(img, pts, n, col, cv::LINE_AA, kShift);
  });
}

void Line(cv::Mat& img, cv::Point2d a, cv::Point2d b, double width_px, const cv::Scalar& col) {
  const cv::Point2d d = b - a;
  const double len = std::hypot(d.x, d.y);
  if (len < 1e-9) return;
  const cv::Point2d n(-d.y / len * width_px * 0.5, d.x / len * width_px * 0.5);
  const cv::Point2d q[4] = {a + n, b + n, b - n, a - n};
  Quad(img, q, 4, col);
}

// A rotated rectangle centred at c, half sizes (hx along dir, hy across).
void Rect(cv::Mat& img, cv::Point2d c, cv::Point2d dir, double hx, double hy,
          const cv::Scalar& col) {
  const cv::Point2d n(-dir.y, dir.x);
  const cv::Point2d q[4] = {c + dir * hx + n * hy, c - dir * hx + n * hy, c - dir * hx - n * hy,
                            c + dir * hx - n * hy};
  Quad(img, q, 4, col);
}

cv::Scalar Scale(const cv::Scalar& c, double f) {
  return cv::Scalar(c[0] * f, c[1] * f, c[2] * f);
}

// The procedural ground, painted in named steps that share one random stream (the order of the
// steps and of the draws inside them is part of the texture). Coordinates are texture pixels;
// ppm_ texture pixels per metre.
class GroundPainter {
 public:
  GroundPainter(const GroundSpec& spec, uint64_t seed)
      : spec_(spec),
        size_(spec.size_px),
        ppm_(1.0 / spec.m_per_px),
        rng_(seed * 0x9E3779B97F4A7C15ull + 0x1234567ull),
        u01_(0, 1) {}

  cv::Mat Paint(uint64_t seed) {
    const int size = size_;
    // Parcels.
    std::vector<Poly> polys;
    std::vector<Segment> segs;
    const Poly square = {
        {0, 0}, {double(size), 0}, {double(size), double(size)}, {0, double(size)}};
    const double min_area = 2.5e4 * ppm_ * ppm_;  // 2.5 ha, about 160 m x 160 m
    Subdivide(square, 0, min_area, rng_, &polys, &segs);
    MakeFields(polys);
    PaintFields();
    PlantWoods();
    // Roads, tracks and hedgerows on the parcel boundaries; the tile edges are main roads.
    for (const Segment& s : segs) Road(s.a, s.b, s.level);
    Road({0, 0}, {double(size), 0}, 0);
    Road({0, 0}, {0, double(size)}, 0);
    BuildSettlements();
    PlantSingleTrees();
    AddGrain(seed);
    return img_;
  }

 private:
  // Shadow offset per metre of height (texture px per px) and the shadow colour.
  const cv::Point2d sun_{0.55, 0.35};
  const cv::Scalar shadow_ = Bgr(38, 46, 36);

  double Uni(double a, double b) { return a + (b - a) * u01_(rng_); }
  // fields_: a kind and look per parcel; ids_ (CV_16U): the parcel of every texture pixel.
  void MakeFields(const std::vector<Poly>& polys) {
    const GroundSpec& spec = spec_;
    const int size = size_;
    std::mt19937_64& rng = rng_;
    std::vector<Field>& fields = fields_;
    const float tree_w = static_cast<float>(spec.trees), bld_w = static_cast<float>(spec.buildings);
    const double weights[kTypeCount] = {
        0.26, 0.14, 0.14, 0.16, 0.12 * 2 * tree_w, 0.10 * 2 * bld_w, 0.04 * 2 * tree_w};
    std::discrete_distribution<int> pick_type(std::begin(weights), std::end(weights));
    const cv::Vec3f palette[kTypeCount][3] = {
        {{60, 125, 95}, {70, 140, 110}, {55, 110, 80}},      // crop (BGR)
        {{110, 170, 190}, {95, 155, 175}, {120, 180, 200}},  // wheat
        {{80, 105, 130}, {70, 90, 112}, {95, 120, 145}},     // soil
        {{95, 150, 135}, {85, 140, 120}, {100, 160, 145}},   // meadow
        {{42, 72, 48}, {38, 64, 44}, {48, 80, 55}},          // forest floor
        {{90, 135, 120}, {95, 140, 128}, {85, 125, 115}},    // village lawns
        {{70, 130, 105}, {65, 120, 100}, {75, 135, 110}},    // orchard grass
    };
    for (const Poly& p : polys) {
      Field f;
      f.poly = p;
      f.type = pick_type(rng);
      const cv::Vec3f base = palette[f.type][rng() % 3];
      const float jitter = static_cast<float>(Uni(0.85, 1.15));
      f.bgr = base * jitter;
      const double ang = Uni(0, M_PI);
      f.stripe_cos = static_cast<float>(std::cos(ang));
      f.stripe_sin = static_cast<float>(std::sin(ang));
      f.stripe_period = static_cast<float>(Uni(2.5, 6.0));
      const bool striped = f.type == kCrop || f.type == kWheat || f.type == kSoil;
      f.stripe_amp = striped ? static_cast<float>(Uni(0.04, 0.12)) : 0.f;
      f.noise_amp = static_cast<float>(f.type == kMeadow ? 0.18 : Uni(0.06, 0.14));
      fields.push_back(f);
    }
    ids_.create(size, size, CV_16U);
    ids_.setTo(cv::Scalar(0));
    cv::Mat& ids = ids_;
    for (size_t i = 0; i < fields.size(); ++i) {
      std::vector<cv::Point> pts;
      for (const auto& q : fields[i].poly) pts.push_back(Fix(q));
      cv::fillConvexPoly(ids, pts, cv::Scalar(static_cast<double>(i)), cv::LINE_8, kShift);
    }
  }

  // img_: every parcel in its colour, with multi-scale brightness variation and, on crops,
  // wheat and soil, stripes.
  void PaintFields() {
    const int size = size_;
    std::mt19937_64& rng = rng_;
    cv::Mat& img = img_;
    const cv::Mat& ids = ids_;
    std::vector<Field>& fields = fields_;
    cv::Mat macro = TileNoise(size, 4, rng) * 0.5f + TileNoise(size, 16, rng) * 0.5f;
    cv::Mat mid = TileNoise(size, std::min(size / 4, 64), rng) * 0.6f +
                  TileNoise(size, std::min(size / 4, 256), rng) * 0.4f;
    img.create(size, size, CV_8UC3);
    for (int v = 0; v < size; ++v) {
      const uint16_t* id = ids.ptr<uint16_t>(v);
      const float* ma = macro.ptr<float>(v);
      const float* mi = mid.ptr<float>(v);
      cv::Vec3b* out = img.ptr<cv::Vec3b>(v);
      for (int u = 0; u < size; ++u) {
        const Field& f = fields[id[u]];
        float m = 1.f + 0.10f * ma[u] + f.noise_amp * mi[u];
        if (f.stripe_amp > 0)
          m += f.stripe_amp *
               std::sin(6.2831853f * (u * f.stripe_cos + v * f.stripe_sin) / f.stripe_period);
        out[u] = cv::Vec3b(cv::saturate_cast<uint8_t>(f.bgr[0] * m),
                           cv::saturate_cast<uint8_t>(f.bgr[1] * m),
                           cv::saturate_cast<uint8_t>(f.bgr[2] * m));
      }
    }
  }

  // A tree of radius r_m metres at c, with its shadow.
  void Tree(cv::Point2d c, double r_m) {
    const double ppm = ppm_;
    cv::Mat& img = img_;
    const double r = r_m * ppm;
    Disc(img, c + sun_ * (1.6 * r), r, shadow_);
    const double g = Uni(0.8, 1.2);
    Disc(img, c, r, Bgr(40 * g, 72 * g, 38 * g));
    Disc(img, c - cv::Point2d(0.3 * r, 0.3 * r), 0.55 * r, Bgr(58 * g, 95 * g, 50 * g));
  }

  // The parcel under texture point p (the texture wraps).
  int FieldAt(cv::Point2d p) const {
    const int size = size_;
    const cv::Mat& ids = ids_;
    const int u = (static_cast<int>(std::floor(p.x)) % size + size) % size;
    const int v = (static_cast<int>(std::floor(p.y)) % size + size) % size;
    return ids.at<uint16_t>(v, u);
  }

  // Trees in the forests (random) and orchards (in rows).
  void PlantWoods() {
    const double ppm = ppm_;
    std::mt19937_64& rng = rng_;
    std::uniform_real_distribution<double>& u01 = u01_;
    std::vector<Field>& fields = fields_;
    for (size_t i = 0; i < fields.size(); ++i) {
      const Field& f = fields[i];
      if (f.type != kForest && f.type != kOrchard) continue;
      cv::Rect2d bb = cv::boundingRect(std::vector<cv::Point2f>(f.poly.begin(), f.poly.end()));
      if (f.type == kForest) {
        const double r_mean = 3.2;
        const int n =
            static_cast<int>(PolyArea(f.poly) / (M_PI * r_mean * r_mean * ppm * ppm) * 1.3);
        for (int k = 0; k < n; ++k) {
          const cv::Point2d c(Uni(bb.x, bb.x + bb.width), Uni(bb.y, bb.y + bb.height));
          if (FieldAt(c) != static_cast<int>(i)) continue;
          Tree(c, Uni(2.2, 4.4));
        }
      } else {
        const double step = Uni(7, 10) * ppm;
        for (double y = bb.y + step / 2; y < bb.y + bb.height; y += step)
          for (double x = bb.x + step / 2; x < bb.x + bb.width; x += step) {
            const cv::Point2d c(x, y);
            if (FieldAt(c) == static_cast<int>(i) && u01(rng) < 0.9) Tree(c, Uni(1.8, 2.6));
          }
      }
    }
  }

  // The parcel boundary a-b of subdivision level `level`: a main road (level 0), a track or a
  // hedgerow with trees, or nothing.
  void Road(cv::Point2d a, cv::Point2d b, int level) {
    const GroundSpec& spec = spec_;
    const double ppm = ppm_;
    std::mt19937_64& rng = rng_;
    std::uniform_real_distribution<double>& u01 = u01_;
    cv::Mat& img = img_;
    const cv::Scalar asphalt = Bgr(92, 92, 96), dirt = Bgr(170, 156, 130);
    const double r = u01(rng);
    if (level <= 0) {
      Line(img, a, b, 9 * ppm, Bgr(150, 150, 140));
      Line(img, a, b, 7 * ppm, asphalt);
    } else if (level <= 2 && r < 0.35 + 0.6 * spec.roads) {
      Line(img, a, b, 3.2 * ppm, dirt);
    } else if (r < 0.5 * (0.3 + spec.trees)) {
      // Hedgerow with trees.
      Line(img, a, b, 2.5 * ppm, Bgr(48, 72, 42));
      const cv::Point2d d = b - a;
      const double len = std::hypot(d.x, d.y);
      for (double s = Uni(0, 8 * ppm); s < len; s += Uni(5, 14) * ppm)
        if (u01(rng) < 0.7) Tree(a + d * (s / len), Uni(2.0, 4.0));
    }
  }

  // A house centred at c, its ridge along dir, with its shadow (sizes in metres).
  void House(cv::Point2d c, cv::Point2d dir, double len_m, double wid_m, double h_m) {
    const double ppm = ppm_;
    std::mt19937_64& rng = rng_;
    cv::Mat& img = img_;
    const cv::Point2d n(-dir.y, dir.x);
    const double hx = 0.5 * len_m * ppm, hy = 0.5 * wid_m * ppm;
    Rect(img, c + sun_ * (h_m * ppm), dir, hx, hy, shadow_);
    const int kind = static_cast<int>(rng() % 4);
    const cv::Scalar roof = kind == 0   ? Bgr(160, 78, 58)
                            : kind == 1 ? Bgr(118, 118, 124)
                            : kind == 2 ? Bgr(78, 76, 80)
                                        : Bgr(185, 178, 170);
    // Gable roof: the two halves lit differently.
    Rect(img, c + n * (hy * 0.5), dir, hx, hy * 0.5, roof);
    Rect(img, c - n * (hy * 0.5), dir, hx, hy * 0.5, Scale(roof, 0.72));
  }

  // Villages (streets with rows of houses) and farmsteads.
  void BuildSettlements() {
    const GroundSpec& spec = spec_;
    const double ppm = ppm_;
    std::mt19937_64& rng = rng_;
    std::uniform_real_distribution<double>& u01 = u01_;
    cv::Mat& img = img_;
    std::vector<Field>& fields = fields_;
    for (size_t i = 0; i < fields.size(); ++i) {
      const Field& f = fields[i];
      if (f.type == kVillage) {
        // Streets along the parcel's longest edge, houses in rows on both sides.
        size_t best = 0;
        double best_len = 0;
        for (size_t k = 0; k < f.poly.size(); ++k) {
          const cv::Point2d d = f.poly[(k + 1) % f.poly.size()] - f.poly[k];
          if (std::hypot(d.x, d.y) > best_len) best_len = std::hypot(d.x, d.y), best = k;
        }
        const cv::Point2d d0 = f.poly[(best + 1) % f.poly.size()] - f.poly[best];
        const cv::Point2d dir = d0 * (1.0 / best_len), n(-dir.y, dir.x);
        const cv::Point2d c = Centroid(f.poly);
        const double extent = std::sqrt(PolyArea(f.poly)) * 1.5;
        const double row_gap = Uni(38, 50) * ppm;
        for (double off = -extent; off <= extent; off += row_gap) {
          const cv::Point2d a = c + n * off - dir * extent;
          // Street only where it lies inside the parcel: draw in short pieces.
          const double piece = 6 * ppm;
          for (double s = 0; s < 2 * extent; s += piece) {
            const cv::Point2d p = a + dir * s;
            if (FieldAt(p) == static_cast<int>(i) &&
                FieldAt(p + dir * piece) == static_cast<int>(i))
              Line(img, p, p + dir * (piece + 0.5), 5 * ppm, Bgr(105, 104, 104));
          }
          for (int side = -1; side <= 1; side += 2)
            for (double s = Uni(0, 10) * ppm; s < 2 * extent; s += Uni(14, 24) * ppm) {
              const cv::Point2d hc = a + dir * s + n * (side * Uni(10, 14) * ppm);
              if (FieldAt(hc) != static_cast<int>(i) || u01(rng) > 0.85) continue;
              const double len = Uni(8, 15), wid = Uni(6.5, 10);
              House(hc, dir, len, wid, Uni(4, 8));
              if (u01(rng) < 0.5 * (0.3 + spec.trees))
                Tree(hc + n * (side * Uni(8, 11) * ppm) + dir * (Uni(-6, 6) * ppm), Uni(1.8, 3.5));
            }
        }
      } else if ((f.type == kCrop || f.type == kWheat || f.type == kMeadow) &&
                 u01(rng) < 0.12 + 0.25 * spec.buildings) {
        // A farmstead near the parcel's first corner.
        const cv::Point2d c0 = f.poly[0] + (Centroid(f.poly) - f.poly[0]) * Uni(0.15, 0.3);
        const double ang = Uni(0, M_PI);
        const cv::Point2d dir(std::cos(ang), std::sin(ang)), n(-dir.y, dir.x);
        Rect(img, c0, dir, 28 * ppm, 22 * ppm, Bgr(140, 135, 120));  // yard
        House(c0 + n * (-8 * ppm), dir, Uni(25, 40), Uni(12, 16), Uni(6, 9));
        House(c0 + n * (10 * ppm) + dir * (8 * ppm), dir, Uni(10, 14), Uni(8, 10), Uni(5, 7));
        for (int k = 0; k < 4; ++k)
          Tree(c0 + dir * (Uni(-30, 30) * ppm) + n * (Uni(18, 26) * ppm), Uni(2.5, 4.5));
      }
    }
  }

  // Single trees in the open.
  void PlantSingleTrees() {
    const GroundSpec& spec = spec_;
    const int size = size_;
    std::vector<Field>& fields = fields_;
    const int singles =
        static_cast<int>(spec.trees * 60 * size * size * spec.m_per_px * spec.m_per_px / 1e6);
    for (int k = 0; k < singles; ++k) {
      const cv::Point2d c(Uni(0, size), Uni(0, size));
      const int t = fields[FieldAt(c)].type;
      if (t != kForest && t != kVillage) Tree(c, Uni(2.5, 5));
    }
  }

  // Fine grain: the surface is never perfectly flat.
  void AddGrain(uint64_t seed) {
    const int size = size_;
    cv::Mat& img = img_;
    cv::Mat grain(size, size, CV_16SC3);
    cv::RNG cvrng(seed ^ 0xA5A5A5A5ull);
    cvrng.fill(grain, cv::RNG::NORMAL, 0, 3.0);
    cv::add(img, grain, img, cv::noArray(), CV_8U);
  }

  const GroundSpec& spec_;
  const int size_;
  const double ppm_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u01_;
  std::vector<Field> fields_;
  cv::Mat ids_, img_;
};

}  // namespace

cv::Mat MakeProceduralGround(const GroundSpec& spec, uint64_t seed) {
  return GroundPainter(spec, seed).Paint(seed);
}

cv::Mat LoadPhotoGround(const GroundSpec& spec, const std::string& source) {
  cv::Mat photo = cv::imread(spec.photo_path, cv::IMREAD_COLOR);
  if (photo.empty())
    throw Error(ExitCode::kInputError,
                source + ": key 'ground.photo_path': cannot read image " + spec.photo_path);
  const int w = photo.cols & ~31, h = photo.rows & ~31;
  if (w < 64 || h < 64)
    throw Error(
        ExitCode::kInputError,
        source + ": key 'ground.photo_path': image too small (at least 64x64): " + spec.photo_path);
  photo = photo(cv::Rect(0, 0, w, h));
  cv::Mat fx, fy, fxy, top, bottom, out;
  cv::flip(photo, fx, 1);
  cv::flip(photo, fy, 0);
  cv::flip(photo, fxy, -1);
  cv::hconcat(photo, fx, top);
  cv::hconcat(fy, fxy, bottom);
  cv::vconcat(top, bottom, out);
  return out;
}

cv::Mat MakeGroundTexture(const GroundSpec& spec, uint64_t seed, const std::string& source) {
  if (spec.kind == "photo") return LoadPhotoGround(spec, source);
  return MakeProceduralGround(spec, seed);
}

}  // namespace aw::synth
