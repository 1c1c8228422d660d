// The viewport: the current frame with zoom around the cursor, pan by drag, fit and 1:1, the
// overlay layers, the warning banner, and the side-by-side linked view.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "ui/panels.hpp"
#include "ui/style.hpp"

namespace aw::ui {

TextureCache::~TextureCache() {
  for (Texture& t : textures_) target_->ReleaseTexture(&t);
}

const Texture* TextureCache::Get(Slot slot, std::uint64_t /*serial*/, const cv::Mat& image,
                                 TextureFormat format) {
  if (image.empty()) return nullptr;
  const cv::Mat& h = held_[slot];
  const bool same = textures_[slot].handle != 0 && h.data == image.data && h.size == image.size &&
                    h.type() == image.type() && h.step[0] == image.step[0] &&
                    formats_[slot] == format;
  if (!same) {
    target_->UploadTexture(image, &textures_[slot], format);
    held_[slot] = image;  // a reference: keeps the buffer from being reused while shown
    formats_[slot] = format;
    ++uploads_;
  }
  return &textures_[slot];
}

namespace {

ImU32 WithAlpha(ImU32 c, float a) {
  const unsigned alpha =
      static_cast<unsigned>(std::clamp(a, 0.0f, 1.0f) * ((c >> IM_COL32_A_SHIFT) & 0xFF));
  return (c & ~IM_COL32_A_MASK) | (alpha << IM_COL32_A_SHIFT);
}

ImVec4 TintOf(ImU32 c, float a) {
  ImVec4 v = ImGui::ColorConvertU32ToFloat4(c);
  v.w = std::clamp(a, 0.0f, 1.0f);
  return v;
}

// Image pixel centres at integer coordinates (OpenCV). Screen = origin + size/2 + (p - c) z.
struct Transform {
  ImVec2 origin, size;
  float zoom = 1;
  float cx = 0, cy = 0;
  ImVec2 ToScreen(float x, float y) const {
    return ImVec2(origin.x + size.x * 0.5f + (x - cx) * zoom,
                  origin.y + size.y * 0.5f + (y - cy) * zoom);
  }
  ImVec2 ToScreen(cv::Point2f p) const { return ToScreen(p.x, p.y); }
  cv::Point2f ToImage(ImVec2 s) const {
    return {cx + (s.x - origin.x - size.x * 0.5f) / zoom,
            cy + (s.y - origin.y - size.y * 0.5f) / zoom};
  }
};

Transform MakeTransform(const ViewTransform& v, ImVec2 origin, ImVec2 size, int w, int h) {
  Transform t;
  t.origin = origin;
  t.size = size;
  if (v.fit || w <= 0 || h <= 0) {
    t.zoom = (w > 0 && h > 0)
                 ? std::min(size.x / static_cast<float>(w), size.y / static_cast<float>(h))
                 : 1.0f;
    t.cx = (static_cast<float>(w) - 1) * 0.5f;
    t.cy = (static_cast<float>(h) - 1) * 0.5f;
  } else {
    t.zoom = v.zoom;
    t.cx = v.center_x_px;
    t.cy = v.center_y_px;
  }
  return t;
}

void DrawImageLayer(ImDrawList* dl, const Transform& t, const Texture* tex, ImVec4 tint) {
  if (tex == nullptr) return;
  const ImVec2 a = t.ToScreen(-0.5f, -0.5f);
  const ImVec2 b =
      t.ToScreen(static_cast<float>(tex->width) - 0.5f, static_cast<float>(tex->height) - 0.5f);
  dl->AddImage(tex->id, a, b, ImVec2(0, 0), ImVec2(1, 1), ImGui::ColorConvertFloat4ToU32(tint));
}

// A texture of one texel per cell of cell_px x cell_px image pixels (the tbd grids), its cell
// (0, 0) on the image's top-left pixels.
void DrawGridLayer(ImDrawList* dl, const Transform& t, const Texture* tex, int cell_px,
                   ImVec4 tint) {
  if (tex == nullptr || cell_px <= 0) return;
  const float c = static_cast<float>(cell_px);
  const ImVec2 a = t.ToScreen(-0.5f, -0.5f);
  const ImVec2 b = t.ToScreen(static_cast<float>(tex->width) * c - 0.5f,
                              static_cast<float>(tex->height) * c - 0.5f);
  dl->AddImage(tex->id, a, b, ImVec2(0, 0), ImVec2(1, 1), ImGui::ColorConvertFloat4ToU32(tint));
}

// The track-before-detect heat map of `layer` (kTbdResponse or kTbdStatistic) of frame f.
void DrawTbdLayer(ImDrawList* dl, const Transform& t, TextureCache* textures, const ShownFrame& f,
                  Layer layer, float alpha) {
  const bool response = layer == Layer::kTbdResponse;
  const cv::Mat& img = response ? f.tbd_response_rgba : f.tbd_statistic_rgba;
  DrawGridLayer(dl, t,
                textures->Get(response ? TextureCache::kTbdResponse : TextureCache::kTbdStatistic,
                              f.serial, img, TextureFormat::kAuto),
                f.result->tbd.cell_px, ImVec4(1, 1, 1, alpha));
}

// The screen corners (top-left a, bottom-right b) of pixel box r: pixel edges, not centres.
void ScreenBox(const Transform& t, const cv::Rect2d& r, ImVec2* a, ImVec2* b) {
  *a = t.ToScreen(static_cast<float>(r.x) - 0.5f, static_cast<float>(r.y) - 0.5f);
  *b = t.ToScreen(static_cast<float>(r.x + r.width) - 0.5f,
                  static_cast<float>(r.y + r.height) - 0.5f);
}

void DrawRect(ImDrawList* dl, const Transform& t, const cv::Rect2d& r, ImU32 col, float thickness) {
  ImVec2 a, b;
  ScreenBox(t, r, &a, &b);
  dl->AddRect(a, b, col, 0, 0, thickness);
}

// Only the corners of r (a quarter of each side): a weak candidate, not a detection.
void DrawCorners(ImDrawList* dl, const Transform& t, const cv::Rect2d& r, ImU32 col,
                 float thickness) {
  ImVec2 a, b;
  ScreenBox(t, r, &a, &b);
  const float dx = (b.x - a.x) / 4, dy = (b.y - a.y) / 4;
  for (const ImVec2& c : {a, ImVec2(b.x, a.y), b, ImVec2(a.x, b.y)}) {
    const float sx = c.x == a.x ? dx : -dx, sy = c.y == a.y ? dy : -dy;
    dl->AddLine(c, ImVec2(c.x + sx, c.y), col, thickness);
    dl->AddLine(c, ImVec2(c.x, c.y + sy), col, thickness);
  }
}

void Label(ImDrawList* dl, ImVec2 at, ImU32 col, const char* text) {
  const ImVec2 sz = ImGui::CalcTextSize(text);
  dl->AddRectFilled(ImVec2(at.x - 1, at.y - 1), ImVec2(at.x + sz.x + 3, at.y + sz.y + 1),
                    IM_COL32(0, 0, 0, 170));
  dl->AddText(ImVec2(at.x + 1, at.y), col, text);
}

// Track labels placed so that none overlaps another: each wants to sit just above its box; when
// that spot is taken it tries below the box, then further up and down in label-height steps,
// and is tied to its box by a thin line when it had to move. A label is shifted left as far as
// needed to stay inside the view (it never runs off the right edge).
class LabelLayout {
 public:
  // `bg`: the label's background (dark for most, red for a warning: red text on dark grey is
  // hard to read).
  void Add(ImVec2 box_min, ImVec2 box_max, ImU32 col, ImU32 bg, const char* text) {
    items_.push_back({box_min, box_max, col, bg, text});
  }
  // Rectangles the labels were drawn in (screen pixels), in Add order; `view_max_x`: the view's
  // right edge.
  const std::vector<std::pair<ImVec2, ImVec2>>& Draw(ImDrawList* dl, float view_max_x) {
    placed_.clear();
    const float h = ImGui::GetTextLineHeight() + 2;
    for (Item it : items_) {
      const ImVec2 sz = ImGui::CalcTextSize(it.text.c_str());
      const float w = sz.x + 4;
      const float shift = std::max(0.0f, it.box_min.x - 1 + w - view_max_x);
      it.box_min.x -= shift;  // where the label goes (its tie still meets the box)
      const float above = it.box_min.y - h - 1;
      const float below = it.box_max.y + 2;
      float candidates[10] = {above, below};
      int n = 2;
      for (int step = 1; step <= 4; ++step) {
        candidates[n++] = above - static_cast<float>(step) * h;
        candidates[n++] = below + static_cast<float>(step) * h;
      }
      float y = above;
      for (int i = 0; i < n; ++i) {
        if (Free(it.box_min.x - 1, candidates[i], w, h)) {
          y = candidates[i];
          break;
        }
      }
      const ImVec2 a(it.box_min.x - 1, y);
      const ImVec2 b(a.x + w, a.y + h);
      if (y != above && y != below) {
        const float ly = y < it.box_min.y ? b.y : a.y;
        const float by = y < it.box_min.y ? it.box_min.y : it.box_max.y;
        dl->AddLine(ImVec2(a.x + 2, ly), ImVec2(it.box_min.x + shift, by), it.col, 1.0f);
      }
      dl->AddRectFilled(a, b, it.bg);
      dl->AddText(ImVec2(a.x + 2, a.y + 1), it.col, it.text.c_str());
      placed_.emplace_back(a, b);
    }
    return placed_;
  }

 private:
  struct Item {
    ImVec2 box_min, box_max;
    ImU32 col, bg;
    std::string text;
  };
  bool Free(float x, float y, float w, float h) const {
    for (const auto& [a, b] : placed_)
      if (x < b.x && x + w > a.x && y < b.y && y + h > a.y) return false;
    return true;
  }
  std::vector<Item> items_;
  std::vector<std::pair<ImVec2, ImVec2>> placed_;
};

const LayerState& L(const UiState& s, Layer l) {
  return s.layers[static_cast<size_t>(l)];
}

// The pixel layers and markers of the shown frame's result (difference, masks, flow, features,
// detections), each at its opacity, dimmed by `stale_dim`.
void DrawFrameLayers(const ViewInput& in, TextureCache* textures, const Transform& t,
                     ImDrawList* dl, float stale_dim) {
  const UiState& s = *in.state;
  const ShownFrame* f = in.frame;
  const FrameResult& r = *f->result;
  if (L(s, Layer::kDifference).visible)
    DrawImageLayer(
        dl, t, textures->Get(TextureCache::kHeat, f->serial, f->heat_rgba, TextureFormat::kAuto),
        ImVec4(1, 1, 1, L(s, Layer::kDifference).opacity * stale_dim));
  if (L(s, Layer::kMaskRaw).visible)
    DrawImageLayer(dl, t,
                   textures->Get(TextureCache::kMaskRaw, f->serial, r.detection.mask_raw,
                                 TextureFormat::kAlpha),
                   TintOf(colors::kMaskRaw, L(s, Layer::kMaskRaw).opacity * stale_dim));
  if (L(s, Layer::kMask).visible)
    DrawImageLayer(
        dl, t,
        textures->Get(TextureCache::kMask, f->serial, r.detection.mask, TextureFormat::kAlpha),
        TintOf(colors::kMask, L(s, Layer::kMask).opacity * stale_dim));
  for (Layer l : {Layer::kTbdResponse, Layer::kTbdStatistic})
    if (L(s, l).visible) DrawTbdLayer(dl, t, textures, *f, l, L(s, l).opacity * stale_dim);

  const float radius = std::clamp(t.zoom * 2.5f, 2.0f, 6.0f);
  if (L(s, Layer::kFlow).visible) {
    const float a = L(s, Layer::kFlow).opacity * stale_dim;
    const auto& fp = r.features;
    for (size_t i = 0; i < fp.kept_curr_px.size() && i < fp.kept_prev_px.size(); ++i) {
      const ImVec2 p0 = t.ToScreen(fp.kept_prev_px[i]);
      const ImVec2 p1 = t.ToScreen(fp.kept_curr_px[i]);
      const bool inlier =
          i < r.homography.inlier_mask.size() ? r.homography.inlier_mask[i] != 0 : true;
      dl->AddLine(p0, p1, WithAlpha(inlier ? colors::kFlow : colors::kFeatureDiscarded, a), 1.5f);
      dl->AddCircleFilled(p1, 1.5f, WithAlpha(colors::kFlow, a));
    }
  }
  if (L(s, Layer::kFeatures).visible) {
    const float a = L(s, Layer::kFeatures).opacity * stale_dim;
    for (const cv::Point2f& p : r.features.kept_curr_px)
      dl->AddCircle(t.ToScreen(p), radius, WithAlpha(colors::kFeatureKept, a), 8, 1.2f);
    for (const cv::Point2f& p : r.features.new_px)
      dl->AddCircle(t.ToScreen(p), radius, WithAlpha(colors::kFeatureNew, a), 8, 1.6f);
    for (const DiscardedFeature& d : r.features.discarded) {
      const ImVec2 c = t.ToScreen(d.curr_px);
      const ImU32 col = WithAlpha(colors::kFeatureDiscarded, a);
      dl->AddLine(ImVec2(c.x - radius, c.y - radius), ImVec2(c.x + radius, c.y + radius), col,
                  1.6f);
      dl->AddLine(ImVec2(c.x - radius, c.y + radius), ImVec2(c.x + radius, c.y - radius), col,
                  1.6f);
    }
  }
  if (L(s, Layer::kDetections).visible) {
    const float a = L(s, Layer::kDetections).opacity * stale_dim;
    for (const Detection& d : r.detection.detections)
      DrawRect(dl, t, d.bbox_px, WithAlpha(colors::kDetection, a), 1.5f);
    // Weak candidates (detect.weak_seed_ratio): corners only.
    for (const Detection& w : r.detection.weak_detections)
      DrawCorners(dl, t, w.bbox_px, WithAlpha(colors::kDetection, 0.7f * a), 1.2f);
    // Track-before-detect candidates (tbd.enabled): magenta corners.
    for (const Detection& c : r.tbd.detections)
      DrawCorners(dl, t, c.bbox_px, WithAlpha(colors::kTbdCandidate, 0.8f * a), 1.2f);
  }
}

// One frame's tracker output: yellow previous, red current, green Kalman boxes and labels, at
// opacity `a`; the labels' screen rectangles go to `label_rects` when not null.
void DrawTracks(const UiState& s, const TrackFrame& tracks, const Transform& t, ImDrawList* dl,
                float a, std::vector<std::pair<ImVec2, ImVec2>>* label_rects) {
  char buf[160];
  LabelLayout labels;
  for (const TrackReport& tr : tracks.tracks) {
    if (tr.state == TrackState::kDeleted) continue;
    const bool selected = tr.id == s.selected_track;
    // Tracks without a tracks.csv row in this frame (tentative, or detected too rarely
    // lately: track.show_window_frames) are drawn faint and unlabelled unless selected.
    const bool quiet = !tr.shown && !selected && !tr.warning;
    const float ta = quiet ? 0.4f * a : a;
    const float thick = selected ? 3.0f : quiet ? 1.0f : 1.6f;
    if (tr.has_prev_box)
      DrawRect(dl, t, tr.prev_box_px, WithAlpha(colors::kTrackPrevious, ta), 1.2f);
    if (tr.has_detection && tr.detection_weak)
      DrawCorners(dl, t, tr.detection_box_px, WithAlpha(colors::kTrackCurrent, ta), thick);
    else if (tr.has_detection)
      DrawRect(dl, t, tr.detection_box_px, WithAlpha(colors::kTrackCurrent, ta), thick);
    DrawRect(dl, t, tr.kalman_box_px, WithAlpha(colors::kTrackKalman, ta), thick);
    if (quiet) continue;
    if (std::isfinite(tr.ttc_s) && tr.ttc_s > 0)
      std::snprintf(buf, sizeof buf, "#%d p %.2f tau %.1fs", tr.id, tr.probability, tr.ttc_s);
    else
      std::snprintf(buf, sizeof buf, "#%d p %.2f", tr.id, tr.probability);
    // The selected track says what keeps it from warning (the decision's failing tests).
    if (selected && !tr.warning && !tr.warning_blocked_by.empty()) {
      const size_t used = std::strlen(buf);
      std::snprintf(buf + used, sizeof buf - used, "  not: %s", tr.warning_blocked_by.c_str());
    }
    const cv::Rect2d& k = tr.kalman_box_px;
    const ImVec2 at = t.ToScreen(static_cast<float>(k.x) - 0.5f, static_cast<float>(k.y) - 0.5f);
    const ImVec2 bottom = t.ToScreen(static_cast<float>(k.x + k.width) - 0.5f,
                                     static_cast<float>(k.y + k.height) - 0.5f);
    if (tr.warning)  // white on the banner's red
      labels.Add(at, bottom, IM_COL32(255, 255, 255, 255), IM_COL32(200, 20, 20, 235), buf);
    else
      labels.Add(at, bottom, WithAlpha(IM_COL32(235, 235, 235, 255), a), IM_COL32(0, 0, 0, 170),
                 buf);
  }
  const auto& rects = labels.Draw(dl, t.origin.x + t.size.x);
  if (label_rects != nullptr) *label_rects = rects;
}

// Ground-truth boxes with their labels, at opacity `a`.
void DrawTruth(const std::vector<TruthObject>& truth, const Transform& t, ImDrawList* dl, float a) {
  char buf[48];
  for (const TruthObject& o : truth) {
    const MotRow& g = o.box;
    const cv::Rect2d box(g.x_px, g.y_px, g.w_px, g.h_px);
    DrawRect(dl, t, box, WithAlpha(colors::kTruth, a), 1.0f);
    if (std::isfinite(o.contrast_gl))
      std::snprintf(buf, sizeof buf, "gt %d  %.0f gl", g.id, o.contrast_gl);
    else
      std::snprintf(buf, sizeof buf, "gt %d", g.id);
    const ImVec2 at = t.ToScreen(static_cast<float>(g.x_px), static_cast<float>(g.y_px + g.h_px));
    Label(dl, ImVec2(at.x, at.y + 2), WithAlpha(colors::kTruth, a), buf);
  }
}

// The frame and every visible layer through transform t, the tracks layer from `tracks` (the
// shown result's, or A's in the split A/B view) dimmed by `tracks_dim`. With `tracks_only`
// (either view of the split A/B view) only the frame, the tracks and the ground truth.
void DrawLayers(const ViewInput& in, TextureCache* textures, const Transform& t, ImDrawList* dl,
                std::vector<std::pair<ImVec2, ImVec2>>* label_rects, const TrackFrame* tracks,
                float tracks_dim, bool tracks_only) {
  const UiState& s = *in.state;
  const ShownFrame* f = in.frame;
  if (f == nullptr || !f->result) return;
  const FrameResult& r = *f->result;
  const float stale_dim = in.stale ? 0.5f : 1.0f;

  const cv::Mat& picture = s.color && !f->bgr.empty() ? f->bgr : r.gray;
  DrawImageLayer(dl, t,
                 textures->Get(TextureCache::kFrame, f->serial, picture, TextureFormat::kAuto),
                 ImVec4(1, 1, 1, 1));
  if (!tracks_only) DrawFrameLayers(in, textures, t, dl, stale_dim);
  if (tracks != nullptr && L(s, Layer::kTracks).visible)
    DrawTracks(s, *tracks, t, dl, L(s, Layer::kTracks).opacity * tracks_dim, label_rects);
  if (in.truth != nullptr && L(s, Layer::kTruth).visible)
    DrawTruth(*in.truth, t, dl, L(s, Layer::kTruth).opacity);
}

// The warning banner and a red border around the view [origin, origin + size] while a track of
// `tf` is above the warning threshold.
void DrawWarningBanner(ImDrawList* dl, ImVec2 origin, ImVec2 size, const TrackFrame& tf) {
  if (tf.warnings <= 0) return;
  dl->AddRect(origin, ImVec2(origin.x + size.x, origin.y + size.y), colors::kWarning, 0, 0, 5.0f);
  std::string msg = "WARNING  approaching:";
  char buf[80];
  for (const TrackReport& tr : tf.tracks) {
    if (!tr.warning) continue;
    if (std::isfinite(tr.ttc_s) && tr.ttc_s > 0)
      std::snprintf(buf, sizeof buf, "  #%d p %.2f tau %.1f s", tr.id, tr.probability, tr.ttc_s);
    else
      std::snprintf(buf, sizeof buf, "  #%d p %.2f", tr.id, tr.probability);
    msg += buf;
  }
  const ImVec2 sz = ImGui::CalcTextSize(msg.c_str());
  const float bx = origin.x + std::max(14.0f, (size.x - sz.x) * 0.5f);
  const float by = origin.y + size.y - sz.y - 24;
  dl->PushClipRect(origin, ImVec2(origin.x + size.x, origin.y + size.y), true);
  dl->AddRectFilled(ImVec2(bx - 14, by - 7), ImVec2(bx + sz.x + 14, by + sz.y + 7),
                    IM_COL32(200, 20, 20, 235), 3);
  dl->AddText(ImVec2(bx, by), IM_COL32(255, 255, 255, 255), msg.c_str());
  dl->PopClipRect();
}
// Only the chosen layer, on black (right-hand view of side-by-side).
void DrawSingleLayer(const ViewInput& in, TextureCache* textures, const Transform& t, Layer layer,
                     ImDrawList* dl) {
  const ShownFrame* f = in.frame;
  if (f == nullptr || !f->result) return;
  const FrameResult& r = *f->result;
  const ImVec2 a = t.ToScreen(-0.5f, -0.5f);
  const ImVec2 b =
      t.ToScreen(static_cast<float>(r.gray.cols) - 0.5f, static_cast<float>(r.gray.rows) - 0.5f);
  dl->AddRectFilled(a, b, IM_COL32(0, 0, 0, 255));
  switch (layer) {
    case Layer::kDifference:
      DrawImageLayer(
          dl, t, textures->Get(TextureCache::kHeat, f->serial, f->heat_rgba, TextureFormat::kAuto),
          ImVec4(1, 1, 1, 1));
      break;
    case Layer::kMaskRaw:
      DrawImageLayer(dl, t,
                     textures->Get(TextureCache::kMaskRaw, f->serial, r.detection.mask_raw,
                                   TextureFormat::kAlpha),
                     ImVec4(1, 1, 1, 1));
      break;
    case Layer::kMask:
      DrawImageLayer(
          dl, t,
          textures->Get(TextureCache::kMask, f->serial, r.detection.mask, TextureFormat::kAlpha),
          ImVec4(1, 1, 1, 1));
      break;
    case Layer::kTbdResponse:
    case Layer::kTbdStatistic:
      DrawTbdLayer(dl, t, textures, *f, layer, 1.0f);
      break;
    default:
      DrawImageLayer(dl, t,
                     textures->Get(TextureCache::kFrame, f->serial, r.gray, TextureFormat::kAuto),
                     ImVec4(1, 1, 1, 1));
      break;
  }
  if (layer == Layer::kMask || layer == Layer::kMaskRaw || layer == Layer::kDifference) {
    for (const Detection& d : r.detection.detections)
      DrawRect(dl, t, d.bbox_px, colors::kDetection, 1.0f);
  }
  if (layer == Layer::kTbdResponse || layer == Layer::kTbdStatistic) {
    for (const Detection& c : r.tbd.detections)
      DrawCorners(dl, t, c.bbox_px, colors::kTbdCandidate, 1.2f);
  }
}

// The scale of a tbd heat map (bottom left of a view): the palette from 0 to its end, the end's
// value and, for the statistic, the threshold's mark; a line saying so when the frame has no
// grid (the channel off, or not run on it). `y_offset` (px) stacks several above each other.
void DrawTbdScale(ImDrawList* dl, ImVec2 view_min, ImVec2 view_max, const FrameResult& r,
                  Layer layer, float y_offset) {
  const bool response = layer == Layer::kTbdResponse;
  const bool has = response ? !r.tbd.response_gl.empty() : !r.tbd.statistic_map.empty();
  const float bar_w = 120, bar_h = 10, pad = 6;
  const ImVec2 at(view_min.x + 8, view_max.y - 8 - y_offset - bar_h - ImGui::GetFontSize());
  char label[96];
  if (!has) {
    std::snprintf(label, sizeof label, "%s: no grid (tbd.enabled off, or not run here)",
                  LayerName(layer));
    Label(dl, ImVec2(at.x, at.y + bar_h - 4), IM_COL32(230, 230, 230, 255), label);
    return;
  }
  const double end = response ? kTbdResponseScaleGl : TbdStatisticScale(r.tbd.threshold);
  const ImVec2 box_min(at.x - pad * 0.5f, at.y - pad * 0.5f);
  if (response)
    std::snprintf(label, sizeof label, "response 0-%.0f gl", end);
  else
    std::snprintf(label, sizeof label, "S 0-%g, threshold %g", end, r.tbd.threshold);
  const float text_w = ImGui::CalcTextSize(label).x;
  dl->AddRectFilled(box_min, ImVec2(at.x + bar_w + text_w + 2 * pad, at.y + bar_h + pad * 0.5f),
                    IM_COL32(0, 0, 0, 170), 2);
  constexpr int kSteps = 32;
  for (int i = 0; i < kSteps; ++i) {
    const float x0 = at.x + bar_w * static_cast<float>(i) / kSteps;
    const float x1 = at.x + bar_w * static_cast<float>(i + 1) / kSteps;
    const std::uint32_t rgba = HeatColor((i + 0.5) / kSteps);
    // The palette's RGBA bytes as an opaque ImGui colour.
    const ImU32 col = IM_COL32(rgba & 0xff, (rgba >> 8) & 0xff, (rgba >> 16) & 0xff, 255);
    dl->AddRectFilled(ImVec2(x0, at.y), ImVec2(x1, at.y + bar_h), col);
  }
  if (!response) {
    const float xm = at.x + bar_w * static_cast<float>(r.tbd.threshold / end);
    dl->AddLine(ImVec2(xm, at.y - 2), ImVec2(xm, at.y + bar_h + 2), IM_COL32(255, 255, 255, 255),
                1.5f);
  }
  dl->AddText(ImVec2(at.x + bar_w + pad, at.y + bar_h * 0.5f - ImGui::GetFontSize() * 0.5f),
              IM_COL32(235, 235, 235, 255), label);
}

// Zoom by the wheel around the cursor, pan by dragging, double-click to fit.
void HandleViewInput(const UiState& s, const Transform& t, bool hovered, bool active,
                     CommandQueue* cmds) {
  const ImGuiIO& io = ImGui::GetIO();
  if (hovered && io.MouseWheel != 0.0f) {
    const cv::Point2f p = t.ToImage(io.MousePos);
    const float z = std::clamp(t.zoom * std::pow(1.25f, io.MouseWheel), 0.05f, 64.0f);
    ViewTransform v;
    v.fit = false;
    v.zoom = z;
    v.center_x_px = p.x - (io.MousePos.x - t.origin.x - t.size.x * 0.5f) / z;
    v.center_y_px = p.y - (io.MousePos.y - t.origin.y - t.size.y * 0.5f) / z;
    cmds->push_back(cmd::SetView{v});
  } else if (active && (io.MouseDelta.x != 0 || io.MouseDelta.y != 0) &&
             (ImGui::IsMouseDragging(ImGuiMouseButton_Left, 1.0f) ||
              ImGui::IsMouseDragging(ImGuiMouseButton_Middle, 1.0f))) {
    ViewTransform v;
    v.fit = false;
    v.zoom = t.zoom;
    v.center_x_px = t.cx - io.MouseDelta.x / t.zoom;
    v.center_y_px = t.cy - io.MouseDelta.y / t.zoom;
    cmds->push_back(cmd::SetView{v});
  } else if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
    ViewTransform v = s.view;
    v.fit = true;
    cmds->push_back(cmd::SetView{v});
  }
}

}  // namespace

void DrawViewport(const ViewInput& in, TextureCache* textures, CommandQueue* cmds,
                  ViewportReadout* out) {
  const UiState& s = *in.state;
  *out = ViewportReadout{};

  // Toolbar.
  ImGui::SetCursorPos(ImVec2(8, 5));
  if (ImGui::Button("Fit")) {
    ViewTransform v = s.view;
    v.fit = true;
    cmds->push_back(cmd::SetView{v});
  }
  ImGui::SameLine();
  const ImVec2 full_size = ImGui::GetContentRegionAvail();
  if (ImGui::Button("1:1")) {
    ViewTransform v;
    v.fit = false;
    v.zoom = 1.0f;
    v.center_x_px = (static_cast<float>(s.width_px) - 1) * 0.5f;
    v.center_y_px = (static_cast<float>(s.height_px) - 1) * 0.5f;
    if (!s.view.fit) {
      v.center_x_px = s.view.center_x_px;
      v.center_y_px = s.view.center_y_px;
    }
    cmds->push_back(cmd::SetView{v});
  }
  ImGui::SameLine();
  bool sbs = s.side_by_side;
  if (ImGui::Checkbox("side by side", &sbs)) cmds->push_back(cmd::SetSideBySide{sbs, s.side_layer});
  if (s.side_by_side) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(190);
    if (ImGui::BeginCombo("##sidelayer", LayerName(s.side_layer))) {
      for (Layer l : {Layer::kMask, Layer::kMaskRaw, Layer::kDifference, Layer::kTbdResponse,
                      Layer::kTbdStatistic})
        if (ImGui::Selectable(LayerName(l), l == s.side_layer))
          cmds->push_back(cmd::SetSideBySide{true, l});
      ImGui::EndCombo();
    }
  }
  ImGui::SameLine();
  bool split_on = s.split_ab && in.ab_pinned;
  ImGui::BeginDisabled(!in.ab_pinned);
  if (ImGui::Checkbox("split A/B (A)", &split_on)) cmds->push_back(cmd::SetSplitAB{split_on});
  ImGui::EndDisabled();
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
    ImGui::SetTooltip(in.ab_pinned ? "left: the tracks of the pinned parameters (A); right: those "
                                     "of the current parameters (B)"
                                   : "pin parameters as A first (Tracks tab: Pin as A)");
  ImGui::SameLine();
  // Frame and time, right-aligned in the toolbar.
  char info[160];
  if (s.frame_count > 0) {
    const double t_s = s.current_frame / (s.fps > 0 ? s.fps : 30.0);
    std::snprintf(info, sizeof info, "frame %d / %d   %.2f s   %dx%d", s.current_frame + 1,
                  s.frame_count, t_s, s.width_px, s.height_px);
  } else {
    std::snprintf(info, sizeof info, "no clip open");
  }
  ImGui::SameLine(
      std::max(ImGui::GetCursorPosX() + 8, full_size.x - ImGui::CalcTextSize(info).x - 8));
  ImGui::TextUnformatted(info);

  // Canvas.
  ImGui::SetCursorPos(ImVec2(0, 30));
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const ImVec2 canvas(std::max(avail.x, 16.0f), std::max(avail.y, 16.0f));
  ImGui::InvisibleButton("canvas", canvas,
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered();
  const bool active = ImGui::IsItemActive();
  ImDrawList* dl = ImGui::GetWindowDrawList();

  const int w = in.frame && in.frame->result ? in.frame->result->gray.cols : s.width_px;
  const int h = in.frame && in.frame->result ? in.frame->result->gray.rows : s.height_px;
  const float gap = 4;
  const bool split = s.split_ab && in.ab_pinned;
  const bool two_views = s.side_by_side || split;
  const ImVec2 view_size = two_views ? ImVec2((canvas.x - gap) * 0.5f, canvas.y) : canvas;
  const Transform left = MakeTransform(s.view, origin, view_size, w, h);
  out->canvas_min = origin;
  out->canvas_max = ImVec2(origin.x + view_size.x, origin.y + view_size.y);
  out->zoom = left.zoom;
  out->center_x_px = left.cx;
  out->center_y_px = left.cy;
  // Background only where the frame does not cover the canvas (fill rate is what a software
  // renderer spends its time on).
  {
    const ImVec2 c1(origin.x + canvas.x, origin.y + canvas.y);
    const bool opaque_frame = in.frame && in.frame->result && !two_views;
    const ImVec2 a = opaque_frame ? left.ToScreen(-0.5f, -0.5f) : c1;
    const ImVec2 b = opaque_frame
                         ? left.ToScreen(static_cast<float>(w) - 0.5f, static_cast<float>(h) - 0.5f)
                         : c1;
    const ImU32 bg = IM_COL32(14, 15, 17, 255);
    if (!opaque_frame || a.x >= c1.x || a.y >= c1.y || b.x <= origin.x || b.y <= origin.y) {
      dl->AddRectFilled(origin, c1, bg);
    } else {
      if (a.y > origin.y) dl->AddRectFilled(origin, ImVec2(c1.x, a.y), bg);
      if (b.y < c1.y) dl->AddRectFilled(ImVec2(origin.x, b.y), c1, bg);
      const float y0 = std::max(origin.y, a.y), y1 = std::min(c1.y, b.y);
      if (a.x > origin.x) dl->AddRectFilled(ImVec2(origin.x, y0), ImVec2(a.x, y1), bg);
      if (b.x < c1.x) dl->AddRectFilled(ImVec2(b.x, y0), ImVec2(c1.x, y1), bg);
    }
  }

  const FrameResult* shown = in.frame && in.frame->result ? in.frame->result.get() : nullptr;
  const TrackFrame* b_tracks = shown != nullptr ? shown->tracks.get() : nullptr;
  const float stale_dim = in.stale ? 0.5f : 1.0f;
  dl->PushClipRect(origin, out->canvas_max, true);
  if (split)  // A: the pinned pass's tracks of the frame shown
    DrawLayers(in, textures, left, dl, &out->track_labels, in.ab_a_tracks, 1.0f, true);
  else
    DrawLayers(in, textures, left, dl, &out->track_labels, b_tracks, stale_dim, false);
  if (shown != nullptr && !split) {
    float y_offset = 0;
    for (Layer l : {Layer::kTbdStatistic, Layer::kTbdResponse})
      if (L(s, l).visible) {
        DrawTbdScale(dl, origin, out->canvas_max, *shown, l, y_offset);
        y_offset += ImGui::GetFontSize() + 16;
      }
  }
  dl->PopClipRect();
  Transform right = left;
  if (two_views) {
    right.origin = ImVec2(origin.x + view_size.x + gap, origin.y);
    const ImVec2 rmax(right.origin.x + view_size.x, right.origin.y + view_size.y);
    out->right_min = right.origin;
    out->right_max = rmax;
    dl->PushClipRect(right.origin, rmax, true);
    if (split)  // B: the current parameters' tracks
      DrawLayers(in, textures, right, dl, nullptr, b_tracks, stale_dim, true);
    else
      DrawSingleLayer(in, textures, right, s.side_layer, dl);
    if (!split && shown != nullptr &&
        (s.side_layer == Layer::kTbdResponse || s.side_layer == Layer::kTbdStatistic))
      DrawTbdScale(dl, right.origin, rmax, *shown, s.side_layer, 0);
    dl->PopClipRect();
    if (!split)
      Label(dl, ImVec2(right.origin.x + 6, right.origin.y + 6), IM_COL32(230, 230, 230, 255),
            LayerName(s.side_layer));
  }
  if (split && shown != nullptr) {
    // Each view says whose tracks it shows: A (pinned) or B (current), with the parameter hash.
    const std::string a_tag = "A  " + in.ab_a_hash + "  pinned" +
                              (in.ab_a_tracks == nullptr ? "  (no tracks for this frame)" : "");
    const std::string b_tag = "B  " + in.ab_b_hash + "  current" +
                              (b_tracks == nullptr ? "  (tracks: pass running)" : "");
    Label(dl, ImVec2(origin.x + 6, origin.y + 6), IM_COL32(255, 255, 255, 255), a_tag.c_str());
    Label(dl, ImVec2(right.origin.x + 6, right.origin.y + 6), IM_COL32(255, 255, 255, 255),
          b_tag.c_str());
  }

  // Which view is under the cursor, for zoom/pan and the readout (views are linked).
  const ImGuiIO& io = ImGui::GetIO();
  const bool in_right = two_views && io.MousePos.x >= right.origin.x;
  const Transform& under = in_right ? right : left;
  HandleViewInput(s, under, hovered, active, cmds);
  if (hovered && in.frame && in.frame->result) {
    const FrameResult& r = *in.frame->result;
    const cv::Point2f p = under.ToImage(io.MousePos);
    const int x = static_cast<int>(std::lround(p.x));
    const int y = static_cast<int>(std::lround(p.y));
    if (x >= 0 && y >= 0 && x < r.gray.cols && y < r.gray.rows) {
      out->hovered = true;
      out->pixel_x = x;
      out->pixel_y = y;
      out->gray = r.gray.at<unsigned char>(y, x);
      if (!r.detection.diff.empty()) out->diff = r.detection.diff.at<unsigned char>(y, x);
      if (!r.detection.mask.empty()) out->mask = r.detection.mask.at<unsigned char>(y, x);
      const int cell = r.tbd.cell_px;
      if (cell > 0 && !r.tbd.response_gl.empty() && y / cell < r.tbd.response_gl.rows &&
          x / cell < r.tbd.response_gl.cols) {
        out->tbd_response_gl = r.tbd.response_gl.at<float>(y / cell, x / cell);
        out->tbd_statistic = r.tbd.statistic_map.at<float>(y / cell, x / cell);
      }
    }
  }

  // Warning banner and red frame border while any track is above the warning threshold (in
  // the split A/B view, per view: A's tracks on the left, B's on the right).
  if (split) {
    if (in.ab_a_tracks != nullptr) DrawWarningBanner(dl, origin, view_size, *in.ab_a_tracks);
    if (b_tracks != nullptr) DrawWarningBanner(dl, right.origin, view_size, *b_tracks);
  } else if (b_tracks != nullptr) {
    DrawWarningBanner(dl, origin, canvas, *b_tracks);
  }

  // Stale marker, no-homography notice (about the shown result: B's view when split).
  if (in.frame && in.frame->result) {
    const FrameResult& r = *in.frame->result;
    const ImVec2 note = split ? ImVec2(right.origin.x, origin.y + 22) : origin;
    float y = note.y + 8;
    if (in.stale) {
      Label(dl, ImVec2(note.x + 8, y), IM_COL32(255, 190, 70, 255),
            r.frame_index != s.current_frame ? "decoding / recomputing... (showing an older frame)"
                                             : "recomputing with the new parameters... (stale)");
      y += 18;
    }
    if (in.frame->approximate) {
      Label(dl, ImVec2(note.x + 8, y), IM_COL32(255, 190, 70, 255),
            "approximate: features re-seeded at the previous frame after a far seek; exact once "
            "the background pass reaches this frame");
      y += 18;
    }
    if (r.frame_index > 0 && !r.homography.ok &&
        r.homography.status != HomographyStatus::kNotComputed) {
      char msg[200];
      std::snprintf(msg, sizeof msg, "no usable homography: %s%s%s",
                    HomographyStatusName(r.homography.status),
                    r.homography.reason.empty() ? "" : " - ", r.homography.reason.c_str());
      Label(dl, ImVec2(note.x + 8, y), IM_COL32(200, 200, 200, 255), msg);
    }
  } else if (s.frame_count == 0) {
    const char* msg = "Open a video: type its path on the right, or drop the file on the window.";
    const ImVec2 sz = ImGui::CalcTextSize(msg);
    dl->AddText(ImVec2(origin.x + (canvas.x - sz.x) * 0.5f, origin.y + canvas.y * 0.5f),
                IM_COL32(170, 170, 170, 255), msg);
  }
}

void DrawLayersPanel(const ViewInput& in, CommandQueue* cmds) {
  const UiState& s = *in.state;
  ImGui::TextDisabled("Overlays on the viewport (drawn bottom to top)");
  // The opacity slider carries no text (its grab would cover it): the value is beside it.
  // The names keep their measured width (a checkbox and the longest name); the slider stretches.
  const float value_w = ImGui::CalcTextSize("0.00").x + 4;
  float name_w = 0;
  for (int i = 0; i < kLayerCount; ++i)
    name_w = std::max(name_w, ImGui::CalcTextSize(LayerName(static_cast<Layer>(i))).x);
  name_w += ImGui::GetFrameHeight() + ImGui::GetStyle().ItemInnerSpacing.x + 2;
  if (ImGui::BeginTable("layers", 4, ImGuiTableFlags_SizingStretchProp)) {
    ImGui::TableSetupColumn("layer", ImGuiTableColumnFlags_WidthFixed, name_w);
    ImGui::TableSetupColumn("opacity", ImGuiTableColumnFlags_WidthStretch, 1.0f);
    ImGui::TableSetupColumn("value", ImGuiTableColumnFlags_WidthFixed, value_w);
    ImGui::TableSetupColumn("key", ImGuiTableColumnFlags_WidthFixed, 26.0f);
    const ImU32 swatch[kLayerCount] = {IM_COL32(250, 140, 30, 255),
                                       colors::kMaskRaw,
                                       colors::kMask,
                                       IM_COL32(250, 170, 40, 255),
                                       IM_COL32(190, 55, 85, 255),
                                       colors::kFlow,
                                       colors::kFeatureNew,
                                       colors::kDetection,
                                       colors::kTrackCurrent,
                                       colors::kTruth};
    for (int i = 0; i < kLayerCount; ++i) {
      const Layer layer = static_cast<Layer>(i);
      const LayerState& l = s.layers[static_cast<size_t>(i)];
      ImGui::PushID(i);
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      bool vis = l.visible;
      if (ImGui::Checkbox(LayerName(layer), &vis))
        cmds->push_back(cmd::SetLayer{layer, vis, l.opacity});
      ImGui::TableNextColumn();
      float op = l.opacity;
      ImGui::SetNextItemWidth(-1);
      if (ImGui::SliderFloat("##op", &op, 0.0f, 1.0f, ""))
        cmds->push_back(cmd::SetLayer{layer, l.visible, op});
      ImGui::TableNextColumn();
      ImGui::Text("%.2f", static_cast<double>(l.opacity));
      ImGui::TableNextColumn();
      const ImVec2 p = ImGui::GetCursorScreenPos();
      ImGui::GetWindowDrawList()->AddRectFilled(ImVec2(p.x + 4, p.y + 4),
                                                ImVec2(p.x + 20, p.y + 14), swatch[i]);
      ImGui::Dummy(ImVec2(22, 16));
      ImGui::PopID();
    }
    ImGui::EndTable();
  }
  ImGui::Separator();
  ImGui::TextDisabled("Features:");
  ImGui::SameLine();
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(colors::kFeatureNew), "o new");
  ImGui::SameLine();
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(colors::kFeatureKept), "o kept");
  ImGui::SameLine();
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(colors::kFeatureDiscarded), "x discarded");
  ImGui::TextDisabled("Tracks:");
  ImGui::SameLine();
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(colors::kTrackPrevious), "previous");
  ImGui::SameLine();
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(colors::kTrackCurrent), "current");
  ImGui::SameLine();
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(colors::kTrackKalman), "Kalman");
  ImGui::TextDisabled("Corners only: a weak candidate.");
  ImGui::Separator();
  bool color = s.color;
  if (ImGui::Checkbox("colour frame (C)", &color)) cmds->push_back(cmd::SetColor{color});
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("off: the gray (luma) plane the pipeline works on");
  ImGui::TextDisabled("Wheel: zoom at the cursor. Drag: pan.");
  ImGui::TextDisabled("Double-click: fit.");
  ImGui::Separator();
  // Export: a path typed here, or (empty) a name made of clip, frame and parameter hash.
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
  ImGui::TextWrapped("Export to (empty: a new name from clip, frame and parameters):");
  ImGui::PopStyleColor();
  std::string typed;
  if (in.export_path != nullptr) {
    ImGui::SetNextItemWidth(-1);
    ImGui::InputTextWithHint("##export", in.export_png_default.c_str(), in.export_path,
                             in.export_path_size);
    typed = in.export_path;
  }
  if (ImGui::Button("Export view as PNG")) cmds->push_back(cmd::ExportPng{typed});
  ImGui::SameLine();
  if (ImGui::Button("Export tracks/events")) cmds->push_back(cmd::ExportTracks{typed});
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "tracks.csv, events.json, frames.csv into the folder typed above (empty: %s), as "
        "`aerowatch track --out` writes them",
        in.export_tracks_default.c_str());
}

}  // namespace aw::ui
