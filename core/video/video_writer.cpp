#include "core/video/video_writer.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/common/error.hpp"

namespace aw {
namespace {

std::string AvErr(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(err, buf, sizeof(buf));
  return buf;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

struct VideoWriter::Impl {
  std::string path;
  std::string tmp_path;
  int width = 0;
  int height = 0;
  VideoWriterOptions opts;
  AVFormatContext* fmt = nullptr;
  AVCodecContext* enc = nullptr;
  AVStream* st = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* pkt = nullptr;
  SwsContext* sws = nullptr;
  AVPixelFormat pix = AV_PIX_FMT_NONE;
  int64_t written = 0;
  int64_t last_pts = INT64_MIN;
  bool header_written = false;
  bool closed = false;

  [[noreturn]] void Fail(const std::string& what) const {
    throw Error(ExitCode::kOutputError, path + ": " + what);
  }

  void Free() {
    if (sws) sws_freeContext(sws);
    sws = nullptr;
    av_frame_free(&frame);
    av_packet_free(&pkt);
    avcodec_free_context(&enc);
    if (fmt) {
      if (fmt->pb) avio_closep(&fmt->pb);
      avformat_free_context(fmt);
      fmt = nullptr;
    }
  }

  void Open() {
    const std::string ext = Lower(std::filesystem::path(path).extension().string());
    const char* format_name = nullptr;
    if (ext == ".mp4")
      format_name = "mp4";
    else if (ext == ".mov")
      format_name = "mov";
    else if (ext == ".mkv")
      format_name = "matroska";
    else if (ext == ".avi")
      format_name = "avi";
    else
      Fail("unsupported video extension '" + ext + "' (use .mp4 .mkv .avi .mov)");
    if (!width_ok()) Fail("bad frame size " + std::to_string(width) + "x" + std::to_string(height));
    if (!(opts.fps > 0.0) || !std::isfinite(opts.fps) || opts.fps > 1000.0)
      Fail("bad fps " + std::to_string(opts.fps));
    if (opts.bit_depth != 8 && opts.bit_depth != 10)
      Fail("bit_depth must be 8 or 10, got " + std::to_string(opts.bit_depth));

    const bool odd = (width % 2) != 0 || (height % 2) != 0;
    const bool ten = opts.bit_depth == 10;
    if (opts.codec == "libx264") {
      if (opts.crf < 0 || opts.crf > 51) Fail("crf must be 0..51");
      if (opts.gray)
        pix = ten ? AV_PIX_FMT_GRAY10LE : AV_PIX_FMT_GRAY8;
      else if (odd)
        pix = ten ? AV_PIX_FMT_YUV444P10LE : AV_PIX_FMT_YUV444P;
      else
        pix = ten ? AV_PIX_FMT_YUV420P10LE : AV_PIX_FMT_YUV420P;
    } else if (opts.codec == "mjpeg") {
      if (ten) Fail("mjpeg supports 8-bit only");
      pix = AV_PIX_FMT_YUVJ420P;
    } else if (opts.codec == "ffv1") {
      if (opts.gray)
        pix = ten ? AV_PIX_FMT_GRAY10LE : AV_PIX_FMT_GRAY8;
      else
        pix = ten ? AV_PIX_FMT_YUV420P10LE : AV_PIX_FMT_YUV420P;
    } else {
      Fail("unsupported codec '" + opts.codec + "' (use libx264, mjpeg or ffv1)");
    }
    const AVCodec* codec = avcodec_find_encoder_by_name(opts.codec.c_str());
    if (!codec) Fail("encoder '" + opts.codec + "' is not available in this FFmpeg build");

    const std::filesystem::path p(path);
    tmp_path = (p.parent_path() / ("." + p.filename().string() + ".partial")).string();
    if (p.parent_path().empty()) tmp_path = "." + p.filename().string() + ".partial";

    int err = avformat_alloc_output_context2(&fmt, nullptr, format_name, tmp_path.c_str());
    if (err < 0 || !fmt) Fail("cannot create container (" + AvErr(err) + ")");
    if (avformat_query_codec(fmt->oformat, codec->id, FF_COMPLIANCE_NORMAL) != 1)
      Fail("codec " + opts.codec + " cannot be stored in a " + ext + " file");

    enc = avcodec_alloc_context3(codec);
    if (!enc) Fail("out of memory");
    const AVRational rate = av_d2q(opts.fps, 1000000);
    enc->width = width;
    enc->height = height;
    enc->pix_fmt = pix;
    enc->framerate = rate;
    // AVI is frame based: one tick per frame. Elsewhere a finer clock holds irregular pts.
    enc->time_base = ext == ".avi" ? av_inv_q(rate) : av_mul_q(av_inv_q(rate), AVRational{1, 1000});
    enc->gop_size = std::max(1, opts.gop_frames);
    enc->color_range = AVCOL_RANGE_JPEG;
    enc->colorspace = AVCOL_SPC_SMPTE170M;
    enc->color_primaries = AVCOL_PRI_SMPTE170M;
    enc->color_trc = AVCOL_TRC_SMPTE170M;
    enc->sample_aspect_ratio = AVRational{1, 1};
    enc->thread_count = 2;
    if (opts.codec == "libx264") {
      enc->max_b_frames = std::max(0, opts.b_frames);
      av_opt_set(enc->priv_data, "crf", std::to_string(opts.crf).c_str(), 0);
      if (av_opt_set(enc->priv_data, "preset", opts.preset.c_str(), 0) < 0)
        Fail("unknown libx264 preset '" + opts.preset + "'");
    } else if (opts.codec == "mjpeg") {
      enc->flags |= AV_CODEC_FLAG_QSCALE;
      enc->global_quality = FF_QP2LAMBDA * std::clamp(opts.crf / 4, 2, 31);
      enc->strict_std_compliance = FF_COMPLIANCE_UNOFFICIAL;
    } else if (opts.codec == "ffv1") {
      enc->level = 3;
      enc->gop_size = 1;
      // Level 3 slices lose pixels on tiny frames (FFmpeg 5.1); level 1 has no slices.
      if (width < 64 || height < 64) enc->level = 1;
    }
    if (fmt->oformat->flags & AVFMT_GLOBALHEADER) enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    err = avcodec_open2(enc, codec, nullptr);
    if (err < 0) Fail("cannot open encoder " + opts.codec + " (" + AvErr(err) + ")");

    st = avformat_new_stream(fmt, nullptr);
    if (!st) Fail("out of memory");
    st->time_base = enc->time_base;
    st->avg_frame_rate = rate;
    st->r_frame_rate = rate;
    err = avcodec_parameters_from_context(st->codecpar, enc);
    if (err < 0) Fail("cannot set stream parameters (" + AvErr(err) + ")");

    err = avio_open(&fmt->pb, tmp_path.c_str(), AVIO_FLAG_WRITE);
    if (err < 0) Fail("cannot write (" + AvErr(err) + ")");
    err = avformat_write_header(fmt, nullptr);
    if (err < 0) {
      std::remove(tmp_path.c_str());
      Fail("cannot write the container header (" + AvErr(err) + ")");
    }
    header_written = true;

    frame = av_frame_alloc();
    pkt = av_packet_alloc();
    if (!frame || !pkt) Fail("out of memory");
    frame->format = pix;
    frame->width = width;
    frame->height = height;
    frame->color_range = AVCOL_RANGE_JPEG;
    frame->colorspace = AVCOL_SPC_SMPTE170M;
    err = av_frame_get_buffer(frame, 0);
    if (err < 0) Fail("out of memory (" + AvErr(err) + ")");
  }

  bool width_ok() const { return width > 0 && height > 0 && width <= 16384 && height <= 16384; }

  void Drain(bool flush) {
    int err = avcodec_send_frame(enc, flush ? nullptr : frame);
    if (err < 0 && !(flush && err == AVERROR_EOF)) Fail("encoder failed (" + AvErr(err) + ")");
    for (;;) {
      err = avcodec_receive_packet(enc, pkt);
      if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) break;
      if (err < 0) Fail("encoder failed (" + AvErr(err) + ")");
      av_packet_rescale_ts(pkt, enc->time_base, st->time_base);
      pkt->stream_index = st->index;
      err = av_interleaved_write_frame(fmt, pkt);
      if (err < 0) Fail("write failed (" + AvErr(err) + ")");
    }
  }

  void FillFrame(const cv::Mat& in) {
    const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(pix);
    const bool deep = desc->comp[0].depth > 8;
    const int max_val = (1 << desc->comp[0].depth) - 1;
    const bool is_gray_fmt = desc->nb_components == 1;
    if (in.type() == CV_8UC3) {
      const AVPixelFormat src = AV_PIX_FMT_BGR24;
      sws = sws_getCachedContext(sws, width, height, src, width, height, pix,
                                 SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT, nullptr,
                                 nullptr, nullptr);
      if (!sws) Fail("cannot convert BGR to " + std::string(desc->name));
      const int* coefs = sws_getCoefficients(SWS_CS_ITU601);
      sws_setColorspaceDetails(sws, coefs, 1, coefs, 1, 0, 1 << 16, 1 << 16);
      const uint8_t* src_data[4] = {in.data, nullptr, nullptr, nullptr};
      const int src_stride[4] = {static_cast<int>(in.step[0]), 0, 0, 0};
      sws_scale(sws, src_data, src_stride, 0, height, frame->data, frame->linesize);
      return;
    }
    // Gray input: luma plane directly, chroma neutral.
    for (int y = 0; y < height; ++y) {
      uint8_t* row = frame->data[0] + static_cast<ptrdiff_t>(y) * frame->linesize[0];
      if (in.type() == CV_8UC1) {
        const uint8_t* s = in.ptr<uint8_t>(y);
        if (!deep) {
          std::memcpy(row, s, static_cast<size_t>(width));
        } else {
          uint16_t* d = reinterpret_cast<uint16_t*>(row);
          for (int x = 0; x < width; ++x)
            d[x] = static_cast<uint16_t>((s[x] * max_val + 127) / 255);
        }
      } else {  // CV_16UC1, 10-bit values
        const uint16_t* s = in.ptr<uint16_t>(y);
        if (deep) {
          uint16_t* d = reinterpret_cast<uint16_t*>(row);
          for (int x = 0; x < width; ++x) d[x] = std::min<uint16_t>(s[x], 1023);
        } else {
          for (int x = 0; x < width; ++x)
            row[x] = static_cast<uint8_t>((std::min<int>(s[x], 1023) * 255 + 511) / 1023);
        }
      }
    }
    if (is_gray_fmt) return;
    const int cw = AV_CEIL_RSHIFT(width, desc->log2_chroma_w);
    const int ch = AV_CEIL_RSHIFT(height, desc->log2_chroma_h);
    for (int plane = 1; plane <= 2; ++plane) {
      for (int y = 0; y < ch; ++y) {
        uint8_t* row = frame->data[plane] + static_cast<ptrdiff_t>(y) * frame->linesize[plane];
        if (!deep) {
          std::memset(row, 128, static_cast<size_t>(cw));
        } else {
          uint16_t* d = reinterpret_cast<uint16_t*>(row);
          std::fill(d, d + cw, static_cast<uint16_t>(1 << (desc->comp[0].depth - 1)));
        }
      }
    }
  }
};

VideoWriter::VideoWriter(const std::string& path, int width_px, int height_px,
                         const VideoWriterOptions& opts)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->width = width_px;
  impl_->height = height_px;
  impl_->opts = opts;
  // FFmpeg's own messages would break our one-line errors (which carry FFmpeg's reason);
  // AW_FFMPEG_LOG=1 keeps them for debugging.
  if (!std::getenv("AW_FFMPEG_LOG")) av_log_set_level(AV_LOG_QUIET);
  try {
    impl_->Open();
  } catch (...) {
    impl_->Free();
    if (!impl_->tmp_path.empty()) std::remove(impl_->tmp_path.c_str());
    throw;
  }
}

VideoWriter::~VideoWriter() {
  try {
    Close();
  } catch (...) {
    if (impl_) {
      impl_->Free();
      std::remove(impl_->tmp_path.c_str());
    }
  }
}

void VideoWriter::Write(const cv::Mat& frame, double pts_s) {
  Impl& d = *impl_;
  if (d.closed) d.Fail("Write() after Close()");
  if (frame.cols != d.width || frame.rows != d.height)
    d.Fail("frame is " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
           ", the video is " + std::to_string(d.width) + "x" + std::to_string(d.height));
  const bool ok_type = frame.type() == CV_8UC3 || frame.type() == CV_8UC1 ||
                       (frame.type() == CV_16UC1 && d.opts.bit_depth == 10);
  if (!ok_type) d.Fail("frame type must be CV_8UC3 or CV_8UC1 (CV_16UC1 with bit_depth 10)");
  if (pts_s < 0.0) pts_s = static_cast<double>(d.written) / d.opts.fps;
  const int64_t pts = std::llround(pts_s / av_q2d(d.enc->time_base));
  if (pts <= d.last_pts)
    d.Fail("frame " + std::to_string(d.written) + " timestamp " + std::to_string(pts_s) +
           " s does not increase (at this container's resolution)");
  int err = av_frame_make_writable(d.frame);
  if (err < 0) d.Fail("out of memory (" + AvErr(err) + ")");
  d.FillFrame(frame);
  d.frame->pts = pts;
  d.last_pts = pts;
  d.Drain(false);
  ++d.written;
}

void VideoWriter::Close() {
  if (!impl_ || impl_->closed) return;
  Impl& d = *impl_;
  d.closed = true;
  try {
    d.Drain(true);
    const int err = av_write_trailer(d.fmt);
    if (err < 0) d.Fail("cannot write the container trailer (" + AvErr(err) + ")");
    if (d.fmt->pb) {
      avio_flush(d.fmt->pb);
      if (d.fmt->pb->error < 0) d.Fail("write failed (" + AvErr(d.fmt->pb->error) + ")");
      const int cerr = avio_closep(&d.fmt->pb);
      if (cerr < 0) d.Fail("write failed (" + AvErr(cerr) + ")");
    }
  } catch (...) {
    d.Free();
    std::remove(d.tmp_path.c_str());
    throw;
  }
  d.Free();
  std::error_code ec;
  std::filesystem::rename(d.tmp_path, d.path, ec);
  if (ec) {
    std::remove(d.tmp_path.c_str());
    d.Fail("cannot rename the finished file into place (" + ec.message() + ")");
  }
}

int64_t VideoWriter::frames_written() const {
  return impl_->written;
}

}  // namespace aw
