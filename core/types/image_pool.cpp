#include "core/types/image_pool.hpp"

namespace aw {

cv::Mat ImagePool::Acquire(cv::Size size, int type) {
  for (cv::Mat& m : mats_) {
    // refcount 1: only the pool's own header refers to the buffer.
    if (m.u != nullptr && m.u->refcount == 1 && m.size() == size && m.type() == type) return m;
  }
  // Drop free buffers of another size (the video changed size) before growing.
  for (size_t i = 0; i < mats_.size();) {
    if (mats_[i].u != nullptr && mats_[i].u->refcount == 1 &&
        (mats_[i].size() != size || mats_[i].type() != type)) {
      mats_.erase(mats_.begin() + static_cast<long>(i));
    } else {
      ++i;
    }
  }
  mats_.emplace_back(size, type);
  return mats_.back();
}

}  // namespace aw
