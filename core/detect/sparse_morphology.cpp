#include "core/detect/sparse_morphology.hpp"

#include <algorithm>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "core/detect/row_scan.hpp"

namespace aw {
namespace {

// Bands closer than this many rows are computed as one (fewer OpenCV calls, each with its own
// setup).
constexpr int kMergeGapRows = 16;

// One iteration from src to dst (different buffers, same size).
void OneIteration(int op, const cv::Mat& src, const cv::Mat& kernel, cv::Mat* dst,
                  SparseMorphologyScratch* s) {
  const int rows = src.rows, cols = src.cols;
  dst->create(src.size(), CV_8UC1);
  // The kernel's reach from its (centred) anchor, the larger side for an even size.
  const int rx = kernel.cols / 2, ry = kernel.rows / 2;
  s->first.resize(static_cast<size_t>(rows));
  s->end.resize(static_cast<size_t>(rows));
  for (int y = 0; y < rows; ++y) {
    const uchar* p = src.ptr<uchar>(y);
    const int x0 = FirstNonZero(p, 0, cols);
    s->first[static_cast<size_t>(y)] = x0;
    s->end[static_cast<size_t>(y)] = EndOfNonZero(p, x0, cols);
  }
  // Output bands: rows within ry of a set input row, merged across small gaps; each with the
  // columns within rx of the set input columns of the rows it reaches.
  s->bands.clear();
  int y = 0;
  while (y < rows) {
    while (y < rows && s->first[static_cast<size_t>(y)] >= cols) ++y;
    if (y >= rows) break;
    int last = y;  // the last set input row of the band
    for (int k = y + 1; k < rows && k <= last + 2 * ry + kMergeGapRows; ++k)
      if (s->first[static_cast<size_t>(k)] < cols) last = k;
    int c0 = cols, c1 = 0;
    for (int k = y; k <= last; ++k) {
      c0 = std::min(c0, s->first[static_cast<size_t>(k)]);
      c1 = std::max(c1, s->end[static_cast<size_t>(k)]);
    }
    const int top = std::max(0, y - ry), bottom = std::min(rows, last + ry + 1);
    const int left = std::max(0, c0 - rx), right = std::min(cols, c1 + rx);
    s->bands.emplace_back(left, top, right - left, bottom - top);
    y = last + 1;
  }
  // Zero everything outside the bands, then compute the bands from the whole source (not
  // isolated: their neighbourhood outside the band is read from src, the frame's border is 0).
  int next = 0;
  for (const cv::Rect& b : s->bands) {
    for (int r = next; r < b.y; ++r) std::memset(dst->ptr<uchar>(r), 0, static_cast<size_t>(cols));
    for (int r = b.y; r < b.br().y; ++r) {
      uchar* d = dst->ptr<uchar>(r);
      std::memset(d, 0, static_cast<size_t>(b.x));
      std::memset(d + b.br().x, 0, static_cast<size_t>(cols - b.br().x));
    }
    next = b.br().y;
  }
  for (int r = next; r < rows; ++r) std::memset(dst->ptr<uchar>(r), 0, static_cast<size_t>(cols));
  for (const cv::Rect& b : s->bands) {
    cv::Mat out = (*dst)(b);
    if (op == cv::MORPH_ERODE)
      cv::erode(src(b), out, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    else
      cv::dilate(src(b), out, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
}

}  // namespace

void SparseMorphology(int op, const cv::Mat& src, const cv::Mat& kernel, int iterations,
                      cv::Mat* dst, SparseMorphologyScratch* scratch) {
  CV_Assert(src.type() == CV_8UC1 && !src.isSubmatrix() &&
            (op == cv::MORPH_ERODE || op == cv::MORPH_DILATE));
  if (iterations < 1) {
    src.copyTo(*dst);
    return;
  }
  // OpenCV applies a kernel that is not a full rectangle `iterations` times, and a rectangle
  // once, enlarged: with a constant 0 border both equal iterating the operation.
  const cv::Mat* in = &src;
  for (int i = 1; i <= iterations; ++i) {
    cv::Mat* out = (iterations - i) % 2 == 0 ? dst : &scratch->between;
    OneIteration(op, *in, kernel, out, scratch);
    in = out;
  }
}

void Reconstruct(const cv::Mat& marker, const cv::Mat& mask, cv::Mat* dst,
                 SparseMorphologyScratch* scratch) {
  CV_Assert(marker.type() == CV_8UC1 && mask.type() == CV_8UC1 && marker.size() == mask.size());
  const int rows = mask.rows, cols = mask.cols;
  dst->create(mask.size(), CV_8UC1);
  dst->setTo(cv::Scalar(0));
  std::vector<cv::Point>& stack = scratch->stack;
  stack.clear();
  for (int y = 0; y < rows; ++y) {
    const uchar* mk = marker.ptr<uchar>(y);
    const uchar* m = mask.ptr<uchar>(y);
    for (int x = FirstNonZero(mk, 0, cols); x < cols; x = FirstNonZero(mk, x + 1, cols)) {
      if (!m[x] || dst->ptr<uchar>(y)[x]) continue;
      // Flood fill of mask's component from this seed; dst marks what is filled.
      dst->ptr<uchar>(y)[x] = 255;
      stack.emplace_back(x, y);
      while (!stack.empty()) {
        const cv::Point p = stack.back();
        stack.pop_back();
        for (int ny = std::max(0, p.y - 1); ny <= std::min(rows - 1, p.y + 1); ++ny) {
          const uchar* mr = mask.ptr<uchar>(ny);
          uchar* dr = dst->ptr<uchar>(ny);
          for (int nx = std::max(0, p.x - 1); nx <= std::min(cols - 1, p.x + 1); ++nx)
            if (mr[nx] && !dr[nx]) {
              dr[nx] = 255;
              stack.emplace_back(nx, ny);
            }
        }
      }
    }
  }
}

}  // namespace aw
