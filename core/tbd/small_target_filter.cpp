#include "core/tbd/small_target_filter.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace aw {

namespace {

// Resizes m to rows x cols of type only when it differs (no allocation otherwise).
void Ensure(cv::Mat* m, int rows, int cols, int type) {
  if (m->rows != rows || m->cols != cols || m->type() != type) m->create(rows, cols, type);
}

}  // namespace

int UntrustedBorderCells(const TbdParams& params) {
  const int margin_px = (params.structuring_px << (params.levels - 1)) / 2;
  return (margin_px + params.cell_px - 1) / params.cell_px;
}

void SmallTargetFilter::Run(const cv::Mat& gray, const TbdParams& params) {
  CV_Assert(gray.type() == CV_8UC1 && !gray.empty());
  levels_ = params.levels;
  cell_px_ = params.cell_px;
  image_[0] = gray;
  for (int l = 1; l < levels_; ++l) {
    const cv::Mat& src = image_[l - 1];
    Ensure(&image_[l], (src.rows + 1) / 2, (src.cols + 1) / 2, CV_8UC1);
    cv::pyrDown(src, image_[l], image_[l].size(), cv::BORDER_REPLICATE);
  }
  const cv::Mat element =
      cv::getStructuringElement(cv::MORPH_RECT, {params.structuring_px, params.structuring_px});
  const int gw = (gray.cols + cell_px_ - 1) / cell_px_, gh = (gray.rows + cell_px_ - 1) / cell_px_;
  for (int p = 0; p < kPolarities; ++p) {
    Ensure(&pooled_[p], gh, gw, CV_32F);
    Ensure(&pooled_level_[p], gh, gw, CV_8U);
    pooled_[p].setTo(0);
    pooled_level_[p].setTo(0);
    Ensure(&row_acc_[p], 1, gray.cols, CV_16U);
  }
  for (int l = 0; l < levels_; ++l) {
    const cv::Mat& img = image_[l];
    Ensure(&close_[l], img.rows, img.cols, CV_8UC1);
    Ensure(&open_[l], img.rows, img.cols, CV_8UC1);
    Ensure(&dilated_[l], img.rows, img.cols, CV_8UC1);
    Ensure(&eroded_[l], img.rows, img.cols, CV_8UC1);
    cv::Mat& dil = dilated_[l];
    cv::Mat& ero = eroded_[l];
    // Rectangular elements: OpenCV filters rows then columns (separable max / min).
    cv::dilate(img, dil, element);
    cv::erode(dil, close_[l], element);
    cv::erode(img, ero, element);
    cv::dilate(ero, open_[l], element);
    Pool(l, cell_px_ >> l, params.pooling == TbdPooling::kMean);
  }
}

void SmallTargetFilter::Pool(int level, int block, bool mean) {
  const cv::Mat& img = image_[level];
  const cv::Mat& cl = close_[level];
  const cv::Mat& op = open_[level];
  const int w = img.cols;
  uint16_t* dacc = row_acc_[0].ptr<uint16_t>();
  uint16_t* bacc = row_acc_[1].ptr<uint16_t>();
  const int gh = pooled_[0].rows, gw = pooled_[0].cols;
  for (int gy = 0; gy < gh; ++gy) {
    const int y0 = gy * block, y1 = std::min(img.rows, y0 + block);
    if (y0 >= y1) break;
    std::fill(dacc, dacc + w, uint16_t{0});
    std::fill(bacc, bacc + w, uint16_t{0});
    for (int y = y0; y < y1; ++y) {
      const uint8_t* v = img.ptr<uint8_t>(y);
      const uint8_t* c = cl.ptr<uint8_t>(y);
      const uint8_t* o = op.ptr<uint8_t>(y);
      // close >= I >= open everywhere, so both differences are non-negative.
      if (mean) {
        for (int x = 0; x < w; ++x) {
          dacc[x] = static_cast<uint16_t>(dacc[x] + (c[x] - v[x]));
          bacc[x] = static_cast<uint16_t>(bacc[x] + (v[x] - o[x]));
        }
      } else {
        for (int x = 0; x < w; ++x) {
          dacc[x] = std::max(dacc[x], static_cast<uint16_t>(c[x] - v[x]));
          bacc[x] = std::max(bacc[x], static_cast<uint16_t>(v[x] - o[x]));
        }
      }
    }
    float* pd = pooled_[0].ptr<float>(gy);
    float* pb = pooled_[1].ptr<float>(gy);
    uint8_t* ld = pooled_level_[0].ptr<uint8_t>(gy);
    uint8_t* lb = pooled_level_[1].ptr<uint8_t>(gy);
    for (int gx = 0; gx < gw; ++gx) {
      const int x0 = gx * block, x1 = std::min(w, x0 + block);
      if (x0 >= x1) break;
      float md = 0, mb = 0;
      if (mean) {
        int sd = 0, sb = 0;
        for (int x = x0; x < x1; ++x) {
          sd += dacc[x];
          sb += bacc[x];
        }
        const float n = static_cast<float>((x1 - x0) * (y1 - y0));
        md = static_cast<float>(sd) / n;
        mb = static_cast<float>(sb) / n;
      } else {
        uint16_t a = 0, b = 0;
        for (int x = x0; x < x1; ++x) {
          a = std::max(a, dacc[x]);
          b = std::max(b, bacc[x]);
        }
        md = a;
        mb = b;
      }
      if (md > pd[gx]) {
        pd[gx] = md;
        ld[gx] = static_cast<uint8_t>(level);
      }
      if (mb > pb[gx]) {
        pb[gx] = mb;
        lb[gx] = static_cast<uint8_t>(level);
      }
    }
  }
}

void SmallTargetFilter::ResponseImage(Polarity p, int level, cv::Mat* out) const {
  if (p == Polarity::kDark)
    cv::subtract(close_[level], image_[level], *out);
  else
    cv::subtract(image_[level], open_[level], *out);
}

}  // namespace aw
