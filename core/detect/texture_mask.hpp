// The texture mask of a homography-fallback frame (homography.fallback_model, beyond the
// paper). Over smooth image (a clear sky) |difference| is insensitive to registration error: a
// misregistration of d px over a gradient of g grey/px changes it by only g x d. So when the
// full homography is unconstrained and only a lower-DOF model is available, the detection stage
// runs where the current frame is smooth, and the textured ground (where the same error would
// make blobs) is masked out.
//
// Contract
// - Input: the current frame, CV_8UC1. Output: CV_8U 0/255 of its size, 255 = low texture
//   (detection may run), 0 = textured ground or its margin.
// - A pixel is an edge when its 3x3 morphological gradient (max - min) exceeds
//   texture_edge_grey; it is textured when the share of edges in the texture_window_px square
//   around it exceeds texture_max_edge_density. Textured connected regions smaller than
//   texture_min_region_frac of the frame are compact objects seen against the sky (the target
//   itself), not ground, and are not masked. The masked regions grow by texture_margin_px.
// - The returned image comes from this object's pool and is never written again while anyone
//   holds it (it is published in BaselineFrame::low_texture); other buffers are reused.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "core/homography/homography_params.hpp"
#include "core/types/image_pool.hpp"

namespace aw {

class TextureMasker {
 public:
  cv::Mat LowTextureMask(const cv::Mat& gray, const HomographyParams& params);

 private:
  ImagePool pool_;
  cv::Mat grad_, edges_, density_, textured_, grown_, labels_, stats_, centroids_;
  cv::Mat grad_kernel_, margin_kernel_;
  int margin_key_ = -1;
  std::vector<uchar> keep_;
};

}  // namespace aw
