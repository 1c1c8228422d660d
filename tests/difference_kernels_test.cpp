// The fast kernels of the difference step against their references: the joint-histogram gain
// fit against the sample fit (bit for bit), and the differencer's noise histogram against a
// recount of plain_diff inside valid.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/detect/detect_params.hpp"
#include "core/detect/difference.hpp"
#include "core/types/image_pool.hpp"

namespace {

cv::Mat Textured(cv::Size size, cv::RNG* rng) {
  cv::Mat img(size, CV_8UC1);
  rng->fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(img, img, {0, 0}, 2.0);
  cv::normalize(img, img, 0, 255, cv::NORM_MINMAX);
  return img;
}

// current = gain x previous + offset + noise, a few bright outlier blobs, saturation at both
// ends; valid a random rectangle.
struct FitCase {
  cv::Mat previous, current, valid;
  double gain = 1, offset = 0;
};
FitCase MakeCase(cv::RNG* rng) {
  FitCase c;
  const cv::Size size(rng->uniform(80, 400), rng->uniform(60, 300));
  c.previous = Textured(size, rng);
  c.gain = rng->uniform(0.7, 1.4);
  c.offset = rng->uniform(-20.0, 20.0);
  cv::Mat noise(size, CV_16SC1);
  rng->fill(noise, cv::RNG::NORMAL, 0, rng->uniform(0.5, 4.0));
  cv::Mat cur16;
  c.previous.convertTo(cur16, CV_16S, c.gain, c.offset);
  cur16 += noise;
  cur16.convertTo(c.current, CV_8U);
  for (int k = 0; k < 5; ++k)
    cv::circle(c.current, {rng->uniform(0, size.width), rng->uniform(0, size.height)},
               rng->uniform(2, 12), cv::Scalar(rng->uniform(0, 256)), cv::FILLED);
  c.valid = cv::Mat(size, CV_8UC1, cv::Scalar(0));
  const int x0 = rng->uniform(0, size.width / 4), y0 = rng->uniform(0, size.height / 4);
  c.valid(cv::Rect(x0, y0, size.width - x0 - rng->uniform(0, size.width / 4),
                   size.height - y0 - rng->uniform(0, size.height / 4)))
      .setTo(255);
  return c;
}

TEST(GainFit, JointHistogramFitEqualsTheSampleFitBitForBit) {
  cv::RNG rng(20261213);
  aw::GainFitScratch fast, ref;
  int recovered = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const FitCase c = MakeCase(&rng);
    const aw::GainOffset g = aw::FitGainOffset(c.previous, c.current, c.valid, &fast);
    aw::CollectGainSamples(c.previous, c.current, c.valid, &ref);
    const aw::GainOffset r = aw::FitGainOffsetSamples(&ref);
    // Bit for bit, not within a tolerance.
    EXPECT_EQ(std::memcmp(&g.gain, &r.gain, sizeof(double)), 0)
        << "trial " << trial << ": " << g.gain << " vs " << r.gain;
    EXPECT_EQ(std::memcmp(&g.offset, &r.offset, sizeof(double)), 0)
        << "trial " << trial << ": " << g.offset << " vs " << r.offset;
    if (std::abs(g.gain - c.gain) < 0.03 && std::abs(g.offset - c.offset) < 3.0) ++recovered;
  }
  // The fit is the real one: it finds the brightness model in nearly every case.
  EXPECT_GE(recovered, 36);
}

// The samples are, by definition, every 4th pixel of every 4th row (columns 0, 4, ... on
// sample rows 0, 8, ..., columns 2, 6, ... on rows 4, 12, ...), inside valid, with both frames
// unsaturated (3..252); odd widths leave a tail the vector scan does not cover.
TEST(GainFit, SamplesFollowTheirDefinitionPixelByPixel) {
  cv::RNG rng(31);
  for (int trial = 0; trial < 12; ++trial) {
    FitCase c = MakeCase(&rng);
    // Saturated specks in both frames, so the range test matters everywhere.
    for (int k = 0; k < 300; ++k) {
      const cv::Point q(rng.uniform(0, c.previous.cols), rng.uniform(0, c.previous.rows));
      const uchar value = rng.uniform(0, 2) ? static_cast<uchar>(rng.uniform(0, 4))
                                            : static_cast<uchar>(rng.uniform(251, 256));
      (rng.uniform(0, 2) ? c.previous : c.current).at<uchar>(q) = value;
    }
    aw::GainFitScratch s;
    aw::CollectGainSamples(c.previous, c.current, c.valid, &s);
    std::vector<float> x, y;
    for (int r = 0; r < c.current.rows; r += 4)
      for (int col = (r / 4) % 2 * 2; col < c.current.cols; col += 4) {
        const int p = c.previous.at<uchar>(r, col), q = c.current.at<uchar>(r, col);
        if (c.valid.at<uchar>(r, col) && p >= 3 && p <= 252 && q >= 3 && q <= 252) {
          x.push_back(static_cast<float>(p));
          y.push_back(static_cast<float>(q));
        }
      }
    ASSERT_GT(x.size(), 100u);
    ASSERT_EQ(s.x.size(), x.size()) << "trial " << trial << " size " << c.current.size();
    for (size_t i = 0; i < x.size(); ++i) {
      ASSERT_EQ(s.x[i], x[i]) << i;
      ASSERT_EQ(s.y[i], y[i]) << i;
    }
  }
}

TEST(GainFit, TooFewSamplesGiveTheIdentityInBothFitsAndTheScratchStaysClean) {
  cv::RNG rng(7);
  FitCase c = MakeCase(&rng);
  aw::GainFitScratch fast, ref;
  c.valid.setTo(0);
  c.valid(cv::Rect(0, 0, 8, 8)).setTo(255);  // 4 samples at most
  const aw::GainOffset g = aw::FitGainOffset(c.previous, c.current, c.valid, &fast);
  aw::CollectGainSamples(c.previous, c.current, c.valid, &ref);
  const aw::GainOffset r = aw::FitGainOffsetSamples(&ref);
  EXPECT_EQ(g.gain, 1.0);
  EXPECT_EQ(g.offset, 0.0);
  EXPECT_EQ(r.gain, 1.0);
  EXPECT_EQ(r.offset, 0.0);
  // The joint histogram is left all zero for the next call.
  for (const int v : fast.joint) ASSERT_EQ(v, 0);
  // And a second, full fit with the same scratch is still exact.
  const FitCase d = MakeCase(&rng);
  const aw::GainOffset g2 = aw::FitGainOffset(d.previous, d.current, d.valid, &fast);
  aw::CollectGainSamples(d.previous, d.current, d.valid, &ref);
  const aw::GainOffset r2 = aw::FitGainOffsetSamples(&ref);
  EXPECT_EQ(g2.gain, r2.gain);
  EXPECT_EQ(g2.offset, r2.offset);
}

TEST(FrameDifferencer, NoiseHistogramCountsPlainDiffInsideValid) {
  cv::RNG rng(99);
  aw::ImagePool pool;
  aw::FrameDifferencer differencer;
  aw::DetectParams params;
  for (int trial = 0; trial < 6; ++trial) {
    const cv::Size size(rng.uniform(100, 500), rng.uniform(80, 400));
    const cv::Mat prev = Textured(size, &rng);
    cv::Mat curr;
    prev.convertTo(curr, CV_8U, 1.1, 5.0);
    cv::circle(curr, {size.width / 2, size.height / 2}, 6, cv::Scalar(250), cv::FILLED);
    const cv::Matx33d curr_from_prev(1.0, 0.01, rng.uniform(-6.0, 6.0), -0.01, 1.0,
                                     rng.uniform(-6.0, 6.0), 1e-5, -1e-5, 1.0);
    aw::DifferenceImages out;
    differencer.Run(prev, curr, curr_from_prev, params, &pool, &out, nullptr);
    ASSERT_NE(out.plain_hist, nullptr);
    std::array<long long, 256> expect{};
    long long count = 0;
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x)
        if (out.valid.at<uchar>(y, x)) {
          ++expect[out.plain_diff.at<uchar>(y, x)];
          ++count;
        }
    EXPECT_EQ(out.plain_count, count);
    EXPECT_GT(count, size.area() / 2);
    for (int k = 0; k < 256; ++k) ASSERT_EQ(out.plain_hist[k], expect[static_cast<size_t>(k)]) << k;
    // diff is plain_diff inside valid and 0 outside.
    cv::Mat masked;
    cv::bitwise_and(out.plain_diff, out.valid, masked);
    EXPECT_EQ(cv::countNonZero(masked != out.diff), 0);
  }
}

}  // namespace

// DifferenceRow against the plain per-pixel definition: odd widths (the vector part and the
// tail), rows starting at unaligned offsets of a larger buffer, valid rows that are empty,
// full, one run touching either end, or broken into several runs, with and without the table
// and the masked output.
TEST(DifferenceRow, MatchesThePerPixelDefinition) {
  cv::RNG rng(1213);
  std::vector<uchar> c(600), w(600), w_ref(600), v(600), pd(600), d(600);
  int hist[4 * 256];
  int table[256];
  for (int trial = 0; trial < 400; ++trial) {
    const int n = trial < 70 ? trial + 1 : rng.uniform(1, 560);
    const int off = rng.uniform(0, 33);  // a view into the row, any alignment
    for (int k = 0; k < 600; ++k) {
      c[static_cast<size_t>(k)] = static_cast<uchar>(rng.uniform(0, 256));
      w[static_cast<size_t>(k)] = static_cast<uchar>(rng.uniform(0, 256));
    }
    std::fill(v.begin(), v.end(), 0);
    const int kind = trial % 5;
    if (kind == 1) std::fill(v.begin() + off, v.begin() + off + n, 255);
    if (kind == 2) {  // one run touching the start or the end
      const int len = rng.uniform(0, n + 1);
      const int a = trial % 2 ? 0 : n - len;
      std::fill(v.begin() + off + a, v.begin() + off + a + len, 255);
    }
    if (kind == 3) {  // one run inside
      const int a = rng.uniform(0, n), b = rng.uniform(a, n + 1);
      std::fill(v.begin() + off + a, v.begin() + off + b, 255);
    }
    if (kind == 4)
      for (int k = 0; k < n; ++k) v[static_cast<size_t>(off + k)] = rng.uniform(0, 3) ? 255 : 0;
    const bool with_table = trial % 3 != 0, with_d = trial % 7 != 0;
    const double gain = rng.uniform(0.6, 1.6), offset = rng.uniform(-30.0, 30.0);
    for (int k = 0; k < 256; ++k) table[k] = cv::saturate_cast<uchar>(gain * k + offset);
    w_ref = w;
    std::fill(std::begin(hist), std::end(hist), 0);
    std::fill(d.begin(), d.end(), 7);  // outside [off, off + n) must stay untouched
    const int count = aw::DifferenceRow(c.data() + off, w.data() + off, v.data() + off,
                                        with_table ? table : nullptr, pd.data() + off,
                                        with_d ? d.data() + off : nullptr, n, hist);
    int ref_hist[256] = {0};
    int ref_count = 0;
    for (int k = off; k < off + n; ++k) {
      const size_t i = static_cast<size_t>(k);
      const int wk = with_table ? table[w_ref[i]] : w_ref[i];
      const int a = std::abs(static_cast<int>(c[i]) - wk);
      ASSERT_EQ(w[i], wk) << "trial " << trial << " x " << k - off;
      ASSERT_EQ(pd[i], a) << "trial " << trial << " x " << k - off;
      if (with_d) {
        ASSERT_EQ(d[i], v[i] ? a : 0) << "trial " << trial << " x " << k - off;
      }
      if (v[i]) {
        ++ref_hist[a];
        ++ref_count;
      }
    }
    EXPECT_EQ(count, ref_count) << "trial " << trial;
    for (int k = 0; k < 256; ++k)
      ASSERT_EQ(hist[k] + hist[256 + k] + hist[512 + k] + hist[768 + k], ref_hist[k])
          << "trial " << trial << " bin " << k;
    for (int k = 0; k < 600; ++k)
      if (k < off || k >= off + n) {
        ASSERT_EQ(d[static_cast<size_t>(k)], 7) << "trial " << trial;
        ASSERT_EQ(w[static_cast<size_t>(k)], w_ref[static_cast<size_t>(k)]) << "trial " << trial;
      }
  }
}
