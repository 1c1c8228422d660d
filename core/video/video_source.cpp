#include "core/video/video_source.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/display.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <list>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "core/common/error.hpp"
#include "core/video/image_header.hpp"

namespace aw {
namespace {

namespace fs = std::filesystem;

std::string AvErr(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(err, buf, sizeof(buf));
  return buf;
}

// FFmpeg messages at error level or worse on this thread while counting (the demuxer reports a
// damaged stretch it skips only this way). Messages still go to FFmpeg's default logger, which
// prints them only when AW_FFMPEG_LOG is set (see OpenVideo).
thread_local int* g_av_errors = nullptr;
void CountingLog(void* avcl, int level, const char* fmt, va_list vl) {
  if (level <= AV_LOG_ERROR && g_av_errors) ++*g_av_errors;
  av_log_default_callback(avcl, level, fmt, vl);
}

// One line about a stream for `info`: "video h264 640x480 30 fps, 300 frames (default)".
std::string StreamSummary(const AVStream* s, const char* type) {
  std::string out = type;
  const AVCodecParameters* par = s->codecpar;
  out += std::string(" ") + avcodec_get_name(par->codec_id);
  if (par->codec_type == AVMEDIA_TYPE_VIDEO) {
    out += " " + std::to_string(par->width) + "x" + std::to_string(par->height);
    if (s->avg_frame_rate.num > 0 && s->avg_frame_rate.den > 0) {
      char buf[32];
      std::snprintf(buf, sizeof buf, " %.3g fps", av_q2d(s->avg_frame_rate));
      out += buf;
    }
  }
  if (s->nb_frames > 0) out += ", " + std::to_string(s->nb_frames) + " frames";
  if (s->duration > 0 && s->duration != AV_NOPTS_VALUE) {
    char buf[32];
    std::snprintf(buf, sizeof buf, ", %.2f s",
                  static_cast<double>(s->duration) * av_q2d(s->time_base));
    out += buf;
  }
  if (s->disposition & AV_DISPOSITION_DEFAULT) out += " (default)";
  if (s->disposition & AV_DISPOSITION_ATTACHED_PIC) out += " (attached picture)";
  return out;
}

constexpr size_t kNoteExamples = 5;  // entries a note names (the count says the rest)

// A folder's entries sorted into numbered images (by the last run of digits in the name) and
// the rest, named with the reason ("notes.txt (not an image file)", "sub (a folder)").
struct ImageFolderScan {
  std::map<int64_t, std::string> by_number;  // number -> file name
  int64_t ignored = 0;
  std::vector<std::string> ignored_examples;  // the first kNoteExamples
  std::string duplicate;                      // "two images have the number N: a and b", or empty
};

ImageFolderScan ScanImageFolder(const std::string& dir, std::error_code* ec) {
  ImageFolderScan scan;
  const auto ignore = [&](const fs::directory_entry& e, const char* why) {
    ++scan.ignored;
    if (scan.ignored_examples.size() < kNoteExamples)
      scan.ignored_examples.push_back(e.path().filename().string() + " (" + why + ")");
  };
  for (const auto& e : fs::directory_iterator(dir, *ec)) {
    std::error_code ec2;
    if (!e.is_regular_file(ec2)) {
      // Folders, broken symlinks, devices.
      std::error_code ec3;
      const bool folder = e.is_directory(ec3);
      const bool broken_link = !folder && e.is_symlink(ec3) && !e.exists(ec3);
      ignore(e, folder ? "a folder" : broken_link ? "a broken symlink" : "not a regular file");
      continue;
    }
    std::string ext = e.path().extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    static const char* kExts[] = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"};
    if (std::find_if(std::begin(kExts), std::end(kExts), [&](const char* x) { return ext == x; }) ==
        std::end(kExts)) {
      ignore(e, "not an image file");
      continue;
    }
    const std::string stem = e.path().stem().string();
    size_t end = stem.size();
    while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
    size_t begin = end;
    while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
    if (begin == end || end - begin > 15) {
      ignore(e, "no frame number in the name");
      continue;
    }
    const int64_t number = std::stoll(stem.substr(begin, end - begin));
    const std::string name = e.path().filename().string();
    auto [it, inserted] = scan.by_number.emplace(number, name);
    if (!inserted && scan.duplicate.empty())
      scan.duplicate = "two images have the number " + std::to_string(number) + ": " + it->second +
                       " and " + name;
  }
  return scan;
}

bool ValidRate(AVRational r) {
  return r.num > 0 && r.den > 0 && av_q2d(r) > 0.0 && av_q2d(r) < 10000.0;
}

struct PacketInfo {
  int64_t pts = AV_NOPTS_VALUE;  // presentation timestamp (dts for intra-only streams)
  int64_t dts = AV_NOPTS_VALUE;
  int64_t pos = -1;
  int size = 0;
  bool key = false;
};

}  // namespace

struct VideoSource::Impl {
  VideoInfo info;
  VideoSourceOptions opts;

  // Image folders.
  std::vector<std::string> files;
  std::vector<int64_t> numbers;

  // Video files.
  AVFormatContext* fmt = nullptr;
  AVCodecContext* dec = nullptr;
  const AVCodec* codec = nullptr;
  int stream = -1;
  AVPacket* pkt = nullptr;
  AVFrame* av_frame = nullptr;
  SwsContext* sws_gray = nullptr;
  SwsContext* sws_bgr = nullptr;
  double tb_s = 0.0;  // stream time base in seconds
  bool has_pts = false;
  std::vector<PacketInfo> packets;  // decode order
  std::vector<int64_t> pts_sorted;  // presentation order: frame index -> pts
  std::vector<int64_t> decode_pos;  // frame index -> position in `packets`
  std::vector<int64_t> last_key;    // decode position -> last keyframe position at or before

  // Decoder cursor.
  bool cursor_valid = false;
  int64_t last_out = -1;   // frame index of the last frame the decoder produced
  int64_t read_pos = 0;    // position in `packets` of the next packet to be read
  int64_t min_accept = 0;  // frames before this index after a seek are not trusted
  bool eof_sent = false;
  cv::Mat held_gray, held_bgr;  // last decoded picture, for frames that fail to decode

  // Luma conversion state.
  int lut_format = -1;
  int lut_range = -1;
  std::vector<uint8_t> lut;
  bool direct_luma = false;
  int luma_bytes = 1;

  // LRU cache.
  struct Entry {
    Frame frame;
    std::list<int64_t>::iterator it;
  };
  std::unordered_map<int64_t, Entry> cache;
  std::list<int64_t> lru;  // front = most recently used
  int64_t cache_bytes_used = 0;
  std::vector<cv::Mat> pool_gray, pool_bgr;

  int64_t seq_next = 0;

  [[noreturn]] void Fail(const std::string& what) const {
    throw Error(ExitCode::kInputError, info.path + ": " + what);
  }

  ~Impl() { CloseAv(); }

  void CloseAv() {
    if (sws_gray) sws_freeContext(sws_gray);
    if (sws_bgr) sws_freeContext(sws_bgr);
    sws_gray = sws_bgr = nullptr;
    av_frame_free(&av_frame);
    av_packet_free(&pkt);
    avcodec_free_context(&dec);
    if (fmt) avformat_close_input(&fmt);
  }

  // ---------------------------------------------------------------- opening
  void Open(const std::string& path) {
    info.path = path;
    if (opts.cache_frames < 1) opts.cache_frames = 1;
    if (!(opts.default_fps > 0.0) || !std::isfinite(opts.default_fps)) opts.default_fps = 30.0;
    struct stat st_buf {};
    if (::stat(path.c_str(), &st_buf) != 0) {
      if (errno == ENOENT || errno == ENOTDIR) Fail("no such file or folder");
      Fail(std::string("cannot access (") + std::strerror(errno) + ")");
    }
    if (S_ISDIR(st_buf.st_mode)) {
      if (::access(path.c_str(), R_OK | X_OK) != 0)
        Fail(std::string("cannot read folder (") + std::strerror(errno) + ")");
      OpenImages();
      return;
    }
    if (!S_ISREG(st_buf.st_mode)) Fail("not a regular file or folder");
    if (::access(path.c_str(), R_OK) != 0)
      Fail(std::string("cannot read (") + std::strerror(errno) + ")");
    if (st_buf.st_size == 0) Fail("empty file");
    OpenVideo();
  }

  void OpenImages() {
    info.kind = SourceKind::kImages;
    std::error_code ec;
    const ImageFolderScan scan = ScanImageFolder(info.path, &ec);
    if (ec) Fail("cannot list folder (" + ec.message() + ")");
    if (!scan.duplicate.empty()) Fail(scan.duplicate);
    info.ignored_files = scan.ignored;
    info.ignored_examples = scan.ignored_examples;
    const std::map<int64_t, std::string>& by_number = scan.by_number;
    if (by_number.empty())
      Fail("folder has no numbered images (png, jpg, bmp, tif with a number in the name)");
    for (const auto& [number, name] : by_number) {
      numbers.push_back(number);
      files.push_back((fs::path(info.path) / name).string());
    }
    // Sizes from the file headers, so opening does not decode every image. An image whose
    // header cannot be read keeps its number (a corrupt frame); the size comes from the first
    // readable one.
    ImageHeader first;
    size_t first_index = files.size();
    std::string first_why;
    for (size_t i = 0; i < files.size(); ++i) {
      ImageHeader h;
      std::string why;
      if (!ReadImageHeader(files[i], &h, &why)) {
        ++info.unreadable_images;
        if (info.unreadable_examples.size() < kNoteExamples)
          info.unreadable_examples.push_back(fs::path(files[i]).filename().string() + " (" + why +
                                             ")");
        if (first_why.empty()) first_why = fs::path(files[i]).filename().string() + ": " + why;
        continue;
      }
      if (first_index == files.size()) {
        first_index = i;
        first = h;
        if (h.width_px < 1 || h.height_px < 1 || h.width_px > kMaxSidePx ||
            h.height_px > kMaxSidePx)
          Fail("images are " + std::to_string(h.width_px) + "x" + std::to_string(h.height_px) +
               ", outside the supported 1..8192 per side");
      } else if (h.width_px != first.width_px || h.height_px != first.height_px) {
        Fail("images of mixed sizes: " + fs::path(files[i]).filename().string() + " is " +
             std::to_string(h.width_px) + "x" + std::to_string(h.height_px) + ", " +
             fs::path(files[first_index]).filename().string() + " is " +
             std::to_string(first.width_px) + "x" + std::to_string(first.height_px));
      }
    }
    if (first_index == files.size()) Fail("no image can be read (image " + first_why + ")");
    info.codec = first.format;
    info.width_px = first.width_px;
    info.height_px = first.height_px;
    info.bit_depth = first.bit_depth;
    info.pixel_format = first.channels == 1 ? (first.bit_depth > 8 ? "gray16" : "gray8")
                                            : (first.bit_depth > 8 ? "bgr48" : "bgr24");
    info.frame_count = static_cast<int64_t>(files.size());
    info.fps = opts.default_fps;
    info.fps_assumed = true;
    info.first_number = numbers.front();
    int shown = 0;
    for (size_t i = 1; i < numbers.size(); ++i) {
      const int64_t a = numbers[i - 1] + 1, b = numbers[i] - 1;
      if (b < a) continue;
      info.missing_numbers += b - a + 1;
      if (shown < 5) {
        if (!info.gaps.empty()) info.gaps += ", ";
        info.gaps += a == b ? std::to_string(a) : std::to_string(a) + "-" + std::to_string(b);
      } else if (shown == 5) {
        info.gaps += ", ...";
      }
      ++shown;
    }
    info.variable_frame_rate = info.missing_numbers > 0;
    info.duration_s = static_cast<double>(numbers.back() - numbers.front() + 1) / info.fps;
  }

  int OpenInput() {
    fmt = nullptr;
    const int err = avformat_open_input(&fmt, info.path.c_str(), nullptr, nullptr);
    if (err < 0) {
      fmt = nullptr;
      return err;
    }
    return 0;
  }

  void OpenVideo() {
    // FFmpeg's own messages would break our one-line errors (which carry FFmpeg's reason);
    // AW_FFMPEG_LOG=1 keeps them for debugging.
    if (!std::getenv("AW_FFMPEG_LOG")) av_log_set_level(AV_LOG_QUIET);
    av_log_set_callback(CountingLog);
    info.kind = SourceKind::kVideo;
    int err = OpenInput();
    if (err < 0) Fail("not a video FFmpeg can read (" + AvErr(err) + ")");
    err = avformat_find_stream_info(fmt, nullptr);
    if (err < 0) Fail("cannot read the stream information (" + AvErr(err) + ")");
    // Playlists name other files (or URLs): refused, so what is hashed and read is the media.
    const std::string demuxer = fmt->iformat->name;
    if (demuxer == "hls" || demuxer == "concat" || demuxer == "dash")
      Fail("is a playlist (" + demuxer + "), not a video file: give the media file itself");
    // The main video stream: the one with the most frames the container declares, the default
    // disposition breaking ties (and deciding when no count is declared, as in mkv), else the
    // first; attached pictures (cover art) are not video.
    std::string kinds;
    const auto frames_of = [](const AVStream* s) { return s->nb_frames > 0 ? s->nb_frames : 0; };
    for (unsigned i = 0; i < fmt->nb_streams; ++i) {
      const AVStream* s = fmt->streams[i];
      const char* t = av_get_media_type_string(s->codecpar->codec_type);
      const bool video = s->codecpar->codec_type == AVMEDIA_TYPE_VIDEO &&
                         !(s->disposition & AV_DISPOSITION_ATTACHED_PIC);
      info.streams.push_back(StreamSummary(s, t ? t : "unknown"));
      if (!video) {
        if (!kinds.empty()) kinds += ", ";
        kinds += t ? t : "unknown";
        continue;
      }
      if (stream < 0) {
        stream = static_cast<int>(i);
        continue;
      }
      const AVStream* best = fmt->streams[stream];
      const int64_t a = frames_of(s), b = frames_of(best);
      const bool def = (s->disposition & AV_DISPOSITION_DEFAULT) != 0;
      const bool best_def = (best->disposition & AV_DISPOSITION_DEFAULT) != 0;
      if (a > b || (a == b && def && !best_def)) stream = static_cast<int>(i);
    }
    if (stream >= 0) info.stream_index = stream;
    if (stream < 0)
      Fail("has no video stream" + (kinds.empty() ? std::string() : " (only " + kinds + ")"));
    AVStream* st = fmt->streams[stream];
    const AVCodecParameters* par = st->codecpar;
    codec = avcodec_find_decoder(par->codec_id);
    if (!codec) {
      std::string name = avcodec_get_name(par->codec_id);
      if (par->codec_id == AV_CODEC_ID_NONE && par->codec_tag != 0) {
        char tag[AV_FOURCC_MAX_STRING_SIZE] = {0};
        av_fourcc_make_string(tag, par->codec_tag);
        name = std::string("fourcc ") + tag;
      }
      Fail("unsupported video codec (" + name + ")");
    }
    if (par->width <= 0 || par->height <= 0)
      Fail("video stream has no frame size (damaged or unsupported stream)");
    if (par->width > kMaxSidePx || par->height > kMaxSidePx)
      Fail("video is " + std::to_string(par->width) + "x" + std::to_string(par->height) +
           ", larger than the supported " + std::to_string(kMaxSidePx) + "x" +
           std::to_string(kMaxSidePx));
    OpenDecoder();
    info.codec = codec->name;
    info.width_px = par->width;
    info.height_px = par->height;
    const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(static_cast<AVPixelFormat>(par->format));
    info.pixel_format = desc ? desc->name : "unknown";
    info.bit_depth = desc ? desc->comp[0].depth : 8;
    tb_s = av_q2d(st->time_base);
    if (const uint8_t* m = av_stream_get_side_data(st, AV_PKT_DATA_DISPLAYMATRIX, nullptr)) {
      const double r = av_display_rotation_get(reinterpret_cast<const int32_t*>(m));
      if (std::isfinite(r)) info.rotation_deg = static_cast<int>(std::lround(-r + 360.0)) % 360;
    }
    BuildIndex();
    pkt = av_packet_alloc();
    av_frame = av_frame_alloc();
    if (!pkt || !av_frame) Fail("out of memory");
    Reposition(0);
    // Decode the first frame now: a stream that cannot produce a single picture is refused
    // here rather than yielding black frames, and raw streams learn their rate from it.
    const Frame first = Read(0);
    if (first.corrupt && !produced_picture)
      Fail("the first frame cannot be decoded (" + std::string(codec->name) + " stream damaged)");
    if (info.fps_assumed && !has_pts) {
      if (ValidRate(dec->framerate)) info.fps = av_q2d(dec->framerate);
      info.duration_s = static_cast<double>(info.frame_count) / info.fps;
    }
  }

  void OpenDecoder() {
    avcodec_free_context(&dec);
    dec = avcodec_alloc_context3(codec);
    if (!dec) Fail("out of memory");
    int err = avcodec_parameters_to_context(dec, fmt->streams[stream]->codecpar);
    if (err < 0) Fail("cannot set up the decoder (" + AvErr(err) + ")");
    dec->thread_count = std::max(1, opts.decode_threads);
    dec->thread_type = FF_THREAD_FRAME | FF_THREAD_SLICE;
    dec->pkt_timebase = fmt->streams[stream]->time_base;
    err = avcodec_open2(dec, codec, nullptr);
    if (err < 0)
      Fail("cannot open the " + std::string(codec->name) + " decoder (" + AvErr(err) + ")");
  }

  double packets_end_s = 0;  // the latest end time of any packet of any stream (indexing)
  void BuildIndex() {
    AVStream* st = fmt->streams[stream];
    AVPacket* p = av_packet_alloc();
    if (!p) Fail("out of memory");
    int err = 0;
    bool missing_pts = false;
    int demux_errors = 0;
    g_av_errors = &demux_errors;
    struct StopCounting {
      ~StopCounting() { g_av_errors = nullptr; }
    } stop_counting;
    for (;;) {
      err = ReadPacket(p);
      if (err < 0) break;
      if (p->pts != AV_NOPTS_VALUE && p->stream_index >= 0 &&
          static_cast<unsigned>(p->stream_index) < fmt->nb_streams) {
        const AVStream* ps = fmt->streams[p->stream_index];
        const int64_t start = ps->start_time != AV_NOPTS_VALUE ? ps->start_time : 0;
        packets_end_s = std::max(packets_end_s, static_cast<double>(p->pts - start + p->duration) *
                                                    av_q2d(ps->time_base));
      }
      if (p->stream_index == stream && !(p->flags & AV_PKT_FLAG_DISCARD)) {
        PacketInfo pi;
        pi.pts = p->pts;
        pi.dts = p->dts;
        pi.pos = p->pos;
        pi.size = p->size;
        pi.key = (p->flags & AV_PKT_FLAG_KEY) != 0;
        if (pi.pts == AV_NOPTS_VALUE) missing_pts = true;
        if (p->flags & AV_PKT_FLAG_CORRUPT) ++demux_errors;
        packets.push_back(pi);
      }
      av_packet_unref(p);
    }
    av_packet_free(&p);
    const bool read_error = err != AVERROR_EOF;
    if (packets.empty()) {
      if (read_error) Fail("no video frame could be read (" + AvErr(err) + ")");
      Fail("has no video frames");
    }
    // Timestamps: pts, or dts for streams without reordering; otherwise decode order.
    const bool no_reorder = st->codecpar->video_delay == 0;
    has_pts = true;
    for (PacketInfo& pi : packets) {
      if (pi.pts == AV_NOPTS_VALUE && no_reorder) pi.pts = pi.dts;
      if (pi.pts == AV_NOPTS_VALUE) has_pts = false;
    }
    if (missing_pts && !no_reorder) has_pts = false;
    const int64_t n = static_cast<int64_t>(packets.size());
    if (has_pts) {
      std::vector<std::pair<int64_t, int64_t>> order(static_cast<size_t>(n));
      for (int64_t i = 0; i < n; ++i)
        order[static_cast<size_t>(i)] = {packets[static_cast<size_t>(i)].pts, i};
      std::sort(order.begin(), order.end());
      for (size_t i = 1; i < order.size(); ++i)
        if (order[i].first == order[i - 1].first) has_pts = false;  // duplicate timestamps
      if (has_pts) {
        for (const auto& [pts, pos] : order) {
          pts_sorted.push_back(pts);
          decode_pos.push_back(pos);
        }
      }
    }
    if (!has_pts) {
      pts_sorted.clear();
      decode_pos.clear();
    }
    if (has_pts && (demux_errors > 0 || read_error || saw_read_error)) KeepLostFramesAsGaps();
    last_key.resize(static_cast<size_t>(n));
    int64_t k = 0;
    for (int64_t i = 0; i < n; ++i) {
      if (packets[static_cast<size_t>(i)].key) k = i;
      last_key[static_cast<size_t>(i)] = k;
    }
    const int64_t frames = has_pts ? static_cast<int64_t>(pts_sorted.size()) : n;
    info.frame_count = frames;

    // Frame rate.
    const AVRational avg = st->avg_frame_rate, real = st->r_frame_rate;
    const bool container_timing = has_pts && !(fmt->iformat->flags & AVFMT_NOTIMESTAMPS);
    if (container_timing && ValidRate(avg)) {
      info.fps = av_q2d(avg);
    } else if (container_timing && ValidRate(real)) {
      info.fps = av_q2d(real);
    } else if (container_timing && frames > 1 && pts_sorted.back() > pts_sorted.front()) {
      info.fps = static_cast<double>(frames - 1) /
                 (static_cast<double>(pts_sorted.back() - pts_sorted.front()) * tb_s);
    } else {
      // No container timing. Raw streams: the rate the stream itself declares (H.264 VUI
      // timing), known once the first picture is decoded (see OpenVideo); else the default.
      info.fps_assumed = true;
      info.fps = opts.default_fps;
      if (has_pts && ValidRate(avg)) info.fps = av_q2d(avg);
    }
    if (has_pts && frames > 1) {
      std::vector<double> d;
      for (int64_t i = 1; i < frames; ++i)
        d.push_back(static_cast<double>(pts_sorted[static_cast<size_t>(i)] -
                                        pts_sorted[static_cast<size_t>(i - 1)]) *
                    tb_s);
      std::vector<double> s = d;
      std::nth_element(s.begin(), s.begin() + static_cast<long>(s.size() / 2), s.end());
      const double med = s[s.size() / 2];
      const double tol = std::max(0.01 * med, 1.5 * tb_s) + 1e-9;
      for (double x : d)
        if (std::abs(x - med) > tol) info.variable_frame_rate = true;
      info.duration_s = static_cast<double>(pts_sorted.back() - pts_sorted.front()) * tb_s + med;
    } else {
      info.duration_s = static_cast<double>(n) / info.fps;
    }
    // Truncation: demuxing stopped with an error, or the container declared more frames.
    if (st->nb_frames > 0)
      info.declared_frames = st->nb_frames;
    else if (fmt->duration > 0 && fmt->nb_streams == 1 && !info.fps_assumed &&
             !info.variable_frame_rate)
      // The container's duration is the longest stream's: it says how long the video is only
      // when the video is the file's one stream (audio often runs longer).
      info.declared_frames =
          std::llround(static_cast<double>(fmt->duration) / AV_TIME_BASE * info.fps);
    // With several streams the container's duration is the longest one's: the file is cut
    // short when no stream's packets reach it.
    const bool streams_end_early =
        fmt->nb_streams > 1 && fmt->duration > 0 && packets_end_s > 0 &&
        packets_end_s < static_cast<double>(fmt->duration) / AV_TIME_BASE - 0.5;
    info.truncated = read_error || info.declared_frames > frames + 1 || streams_end_early;
  }

  // After a damaged stretch the demuxer skipped (its packets never arrive): when every interval
  // between presentation times is a whole number of one frame duration (the median interval),
  // the frames between two that arrived were lost, and they keep their numbers as gaps:
  // entries of pts_sorted with an interpolated pts and decode_pos -1, read as corrupt frames.
  // A stream whose intervals are not whole multiples is variable-rate and left as it is.
  void KeepLostFramesAsGaps() {
    const size_t n = pts_sorted.size();
    if (n < 3) return;
    std::vector<int64_t> d(n - 1);
    for (size_t i = 1; i < n; ++i) d[i - 1] = pts_sorted[i] - pts_sorted[i - 1];
    std::vector<int64_t> s = d;
    std::nth_element(s.begin(), s.begin() + static_cast<long>(s.size() / 2), s.end());
    const double median = static_cast<double>(s[s.size() / 2]);
    if (!(median > 0)) return;
    // The frame duration: the mean of the one-frame intervals (timestamps rounded to ticks
    // alternate, 33 and 34 ms at 30 fps), so long gaps count their frames right.
    double sum = 0;
    int64_t ones = 0;
    for (const int64_t x : d)
      if (std::abs(static_cast<double>(x) - median) <= 0.5 * median) {
        sum += static_cast<double>(x);
        ++ones;
      }
    const double med = sum / static_cast<double>(ones);
    const double tol = std::max(0.01 * med, 1.5);  // ticks: rounded timestamps (33, 34 ms)
    int64_t lost = 0;
    for (const int64_t x : d) {
      const double k = std::round(static_cast<double>(x) / med);
      if (k < 1 || std::abs(static_cast<double>(x) - k * med) > tol * k) return;
      lost += static_cast<int64_t>(k) - 1;
    }
    // A damaged timestamp far in the future is not a gap of lost frames.
    if (lost == 0 || lost > 4 * static_cast<int64_t>(n)) return;
    std::vector<int64_t> pts, pos;
    pts.reserve(n + static_cast<size_t>(lost));
    pos.reserve(n + static_cast<size_t>(lost));
    for (size_t i = 0; i < n; ++i) {
      if (i > 0) {
        const int64_t k = std::llround(static_cast<double>(d[i - 1]) / med);
        for (int64_t j = 1; j < k; ++j) {
          pts.push_back(pts_sorted[i - 1] + d[i - 1] * j / k);
          pos.push_back(-1);
        }
      }
      pts.push_back(pts_sorted[i]);
      pos.push_back(decode_pos[i]);
    }
    pts_sorted = std::move(pts);
    decode_pos = std::move(pos);
    info.lost_frames = lost;
  }

  bool IsGap(int64_t index) const { return has_pts && decode_pos[static_cast<size_t>(index)] < 0; }

  // ---------------------------------------------------------------- decoding
  // Puts the demuxer and decoder at the keyframe at decode position `key` (0: the start).
  void Reposition(int64_t key) {
    cursor_valid = false;
    eof_sent = false;
    last_out = -1;
    held_gray.release();
    held_bgr.release();
    if (!has_pts) {
      ReopenAtStart();
      return;
    }
    const PacketInfo& kp = packets[static_cast<size_t>(key)];
    int64_t ts = kp.pts;
    if (kp.dts != AV_NOPTS_VALUE) ts = std::min(ts, kp.dts);
    int err = av_seek_frame(fmt, stream, ts, AVSEEK_FLAG_BACKWARD);
    if (err < 0) {
      ReopenAtStart();
      return;
    }
    avcodec_flush_buffers(dec);
    // Where did the seek land? Read the first packet and find it in the index.
    AVPacket* first = pkt;
    for (;;) {
      err = av_read_frame(fmt, first);
      if (err < 0) {
        ReopenAtStart();
        return;
      }
      if (first->stream_index == stream && !(first->flags & AV_PKT_FLAG_DISCARD)) break;
      av_packet_unref(first);
    }
    int64_t landed = FindPacket(first);
    if (landed < 0 || landed > key) {
      av_packet_unref(first);
      ReopenAtStart();
      return;
    }
    read_pos = landed + 1;
    const int64_t key_frame_index = FrameOfPts(packets[static_cast<size_t>(key)].pts);
    min_accept = key_frame_index < 0 ? 0 : key_frame_index;
    const int s = avcodec_send_packet(dec, first);
    av_packet_unref(first);
    (void)s;  // a failure here shows up as a missing frame, flagged corrupt
    cursor_valid = true;
  }

  // Back to the very start by reopening the file, which works for every demuxer, raw
  // streams included.
  void ReopenAtStart() {
    if (fmt) avformat_close_input(&fmt);
    const int err = OpenInput();
    if (err < 0) Fail("cannot reopen (" + AvErr(err) + ")");
    if (!has_pts) {
      const int e2 = avformat_find_stream_info(fmt, nullptr);
      if (e2 < 0) Fail("cannot reopen (" + AvErr(e2) + ")");
    }
    avcodec_flush_buffers(dec);
    read_pos = 0;
    min_accept = 0;
    eof_sent = false;
    cursor_valid = true;
  }

  int64_t FrameOfPts(int64_t pts) const {
    auto it = std::lower_bound(pts_sorted.begin(), pts_sorted.end(), pts);
    if (it == pts_sorted.end() || *it != pts) return -1;
    return it - pts_sorted.begin();
  }

  int64_t FindPacket(const AVPacket* p) const {
    int64_t pts = p->pts;
    if (pts == AV_NOPTS_VALUE) pts = p->dts;
    const int64_t f = FrameOfPts(pts);
    return f < 0 ? -1 : decode_pos[static_cast<size_t>(f)];
  }

  // Next picture out of the decoder into av_frame. False at the end of the stream.
  // av_read_frame, reading past a damaged stretch: an error other than the end of the file is
  // retried (the demuxer resynchronises) until the file ends or errors persist.
  int ReadPacket(AVPacket* p) {
    int err = 0;
    for (int tries = 0; tries < 32; ++tries) {
      err = av_read_frame(fmt, p);
      if (err >= 0 || err == AVERROR_EOF || err == AVERROR_EXIT) return err;
      if (fmt->pb && avio_feof(fmt->pb)) return err;
      saw_read_error = true;
    }
    return err;
  }
  bool saw_read_error = false;

  bool produced_picture = false;
  int decode_errors_in_row = 0;
  int64_t skip_before = 0;  // frames before this index may skip non-reference pictures
  bool DecodeNextPicture() {
    for (;;) {
      int err = avcodec_receive_frame(dec, av_frame);
      if (err == 0) {
        produced_picture = true;
        return true;
      }
      if (err == AVERROR_EOF) return false;
      if (err != AVERROR(EAGAIN)) {
        // A damaged picture: it is missing from the output. Give up on a decoder that only
        // reports errors.
        if (++decode_errors_in_row > 64) return false;
        continue;
      }
      decode_errors_in_row = 0;
      if (eof_sent) return false;
      for (;;) {
        err = ReadPacket(pkt);
        if (err < 0) {
          avcodec_send_packet(dec, nullptr);
          eof_sent = true;
          break;
        }
        if (pkt->stream_index != stream || (pkt->flags & AV_PKT_FLAG_DISCARD)) {
          av_packet_unref(pkt);
          continue;
        }
        ++read_pos;
        // Far before the frame asked for, pictures nothing refers to need not be decoded.
        AVDiscard skip = AVDISCARD_DEFAULT;
        if (skip_before > 0) {
          const int64_t f = FrameOfPts(pkt->pts != AV_NOPTS_VALUE ? pkt->pts : pkt->dts);
          if (f >= 0 && f < skip_before) skip = AVDISCARD_NONREF;
        }
        dec->skip_frame = skip;
        err = avcodec_send_packet(dec, pkt);
        av_packet_unref(pkt);
        break;  // on error the packet's picture is missing, flagged when asked for
      }
    }
  }

  void PrepareLuma(const AVFrame* f) {
    if (f->format == lut_format && f->color_range == lut_range) return;
    lut_format = f->format;
    lut_range = f->color_range;
    const auto* desc = av_pix_fmt_desc_get(static_cast<AVPixelFormat>(f->format));
    const int depth = desc ? desc->comp[0].depth : 8;
    direct_luma = desc && !(desc->flags & (AV_PIX_FMT_FLAG_RGB | AV_PIX_FMT_FLAG_PAL)) &&
                  !(desc->flags & AV_PIX_FMT_FLAG_BE) && desc->comp[0].plane == 0 &&
                  desc->comp[0].shift == 0 && desc->comp[0].offset == 0 && depth <= 16 &&
                  desc->comp[0].step == (depth > 8 ? 2 : 1);
    luma_bytes = depth > 8 ? 2 : 1;
    const bool full = f->color_range == AVCOL_RANGE_JPEG ||
                      (f->color_range == AVCOL_RANGE_UNSPECIFIED &&
                       (f->format == AV_PIX_FMT_YUVJ420P || f->format == AV_PIX_FMT_YUVJ422P ||
                        f->format == AV_PIX_FMT_YUVJ444P || f->format == AV_PIX_FMT_YUVJ440P ||
                        (desc && desc->nb_components <= 2)));
    const int size = 1 << depth;
    lut.assign(static_cast<size_t>(size), 0);
    const double maxv = size - 1;
    const double lo = full ? 0.0 : 16.0 * size / 256.0;
    const double hi = full ? maxv : 235.0 * size / 256.0;
    for (int v = 0; v < size; ++v) {
      const double x = (v - lo) / (hi - lo) * 255.0;
      lut[static_cast<size_t>(v)] = static_cast<uint8_t>(std::clamp(std::lround(x), 0L, 255L));
    }
    identity_lut = luma_bytes == 1 && full;
  }
  bool identity_lut = false;

  void ToGray(const AVFrame* f, cv::Mat& gray) {
    gray.create(f->height, f->width, CV_8UC1);
    PrepareLuma(f);
    if (direct_luma) {
      for (int y = 0; y < f->height; ++y) {
        const uint8_t* src = f->data[0] + static_cast<ptrdiff_t>(y) * f->linesize[0];
        uint8_t* dst = gray.ptr<uint8_t>(y);
        if (luma_bytes == 1) {
          const cv::Mat plane(f->height, f->width, CV_8UC1, f->data[0],
                              static_cast<size_t>(f->linesize[0]));
          if (identity_lut)
            plane.copyTo(gray);
          else
            cv::LUT(plane, cv::Mat(1, 256, CV_8UC1, lut.data()), gray);
          return;
        } else {
          const size_t mask = lut.size() - 1;
          for (int x = 0; x < f->width; ++x) {
            uint16_t v;
            std::memcpy(&v, src + 2 * x, 2);
            dst[x] = lut[v & mask];
          }
        }
      }
      return;
    }
    sws_gray = sws_getCachedContext(sws_gray, f->width, f->height,
                                    static_cast<AVPixelFormat>(f->format), f->width, f->height,
                                    AV_PIX_FMT_GRAY8, SWS_BILINEAR, nullptr, nullptr, nullptr);
    if (!sws_gray) Fail("cannot convert pixel format to gray");
    uint8_t* dst[4] = {gray.data, nullptr, nullptr, nullptr};
    int stride[4] = {static_cast<int>(gray.step[0]), 0, 0, 0};
    sws_scale(sws_gray, f->data, f->linesize, 0, f->height, dst, stride);
  }

  void ToBgr(const AVFrame* f, cv::Mat& bgr) {
    bgr.create(f->height, f->width, CV_8UC3);
    sws_bgr = sws_getCachedContext(
        sws_bgr, f->width, f->height, static_cast<AVPixelFormat>(f->format), f->width, f->height,
        AV_PIX_FMT_BGR24, SWS_BILINEAR | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT, nullptr, nullptr,
        nullptr);
    if (!sws_bgr) Fail("cannot convert pixel format to BGR");
    const int full = f->color_range == AVCOL_RANGE_JPEG ? 1 : 0;
    int* inv = nullptr;
    int* tab = nullptr;
    int src_range = 0, dst_range = 0, brightness = 0, contrast = 0, saturation = 0;
    if (sws_getColorspaceDetails(sws_bgr, &inv, &src_range, &tab, &dst_range, &brightness,
                                 &contrast, &saturation) >= 0 &&
        f->color_range != AVCOL_RANGE_UNSPECIFIED && src_range != full) {
      sws_setColorspaceDetails(sws_bgr, inv, full, tab, dst_range, brightness, contrast,
                               saturation);
    }
    uint8_t* dst[4] = {bgr.data, nullptr, nullptr, nullptr};
    int stride[4] = {static_cast<int>(bgr.step[0]), 0, 0, 0};
    sws_scale(sws_bgr, f->data, f->linesize, 0, f->height, dst, stride);
  }

  // ---------------------------------------------------------------- cache
  static cv::Mat Acquire(std::vector<cv::Mat>& pool, int rows, int cols, int type) {
    for (size_t i = 0; i < pool.size(); ++i) {
      cv::Mat& m = pool[i];
      if (m.rows == rows && m.cols == cols && m.type() == type && m.u && m.u->refcount == 1) {
        cv::Mat out = m;
        pool.erase(pool.begin() + static_cast<long>(i));
        return out;
      }
    }
    return cv::Mat(rows, cols, type);
  }

  static int64_t BytesOf(const Frame& f) {
    return static_cast<int64_t>(f.gray.total() * f.gray.elemSize() +
                                f.bgr.total() * f.bgr.elemSize());
  }

  void Insert(const Frame& f) {
    auto found = cache.find(f.index);
    if (found != cache.end()) {
      cache_bytes_used -= BytesOf(found->second.frame);
      lru.erase(found->second.it);
      cache.erase(found);
    }
    lru.push_front(f.index);
    cache.emplace(f.index, Entry{f, lru.begin()});
    cache_bytes_used += BytesOf(f);
    while (lru.size() > 1 && (static_cast<int64_t>(lru.size()) > opts.cache_frames ||
                              cache_bytes_used > opts.cache_bytes)) {
      const int64_t victim = lru.back();
      lru.pop_back();
      auto v = cache.find(victim);
      cache_bytes_used -= BytesOf(v->second.frame);
      Recycle(v->second.frame);
      cache.erase(v);
    }
  }

  // Frames decoded for Read() go into the cache; those for Next() only feed the buffer pool.
  bool caching = true;
  void Keep(Frame& f) {
    if (caching)
      Insert(f);
    else
      Recycle(f);
  }

  void Recycle(Frame& f) {
    // Enough for the frames a consumer holds at once (the pipeline's baseline ring keeps up to
    // baseline.frames = 16 grays, plus those in flight), so decoding reuses buffers instead of
    // allocating one per frame.
    constexpr size_t kPoolMax = 24;
    if (!f.gray.empty()) {
      pool_gray.push_back(f.gray);
      if (pool_gray.size() > kPoolMax) pool_gray.erase(pool_gray.begin());
    }
    if (!f.bgr.empty()) {
      pool_bgr.push_back(f.bgr);
      if (pool_bgr.size() > kPoolMax) pool_bgr.erase(pool_bgr.begin());
    }
  }

  Frame MakeFromPicture(int64_t index) {
    if (av_frame->width != info.width_px || av_frame->height != info.height_px) {
      // A picture of another size (a resolution change mid-stream): not usable as this frame.
      return MakeHeld(index);
    }
    Frame f;
    f.index = index;
    f.time_s = TimeOf(index);
    f.gray = Acquire(pool_gray, av_frame->height, av_frame->width, CV_8UC1);
    ToGray(av_frame, f.gray);
    if (opts.bgr) {
      f.bgr = Acquire(pool_bgr, av_frame->height, av_frame->width, CV_8UC3);
      ToBgr(av_frame, f.bgr);
    }
    f.corrupt = (av_frame->flags & AV_FRAME_FLAG_CORRUPT) != 0 || av_frame->decode_error_flags != 0;
    held_gray = f.gray;
    held_bgr = f.bgr;
    return f;
  }

  Frame MakeHeld(int64_t index) {
    Frame f;
    f.index = index;
    f.time_s = TimeOf(index);
    f.corrupt = true;
    if (!held_gray.empty())
      f.gray = held_gray.clone();
    else
      f.gray = cv::Mat::zeros(info.height_px, info.width_px, CV_8UC1);
    if (opts.bgr) {
      if (!held_bgr.empty())
        f.bgr = held_bgr.clone();
      else
        f.bgr = cv::Mat::zeros(info.height_px, info.width_px, CV_8UC3);
    }
    return f;
  }

  double TimeOf(int64_t index) const {
    if (info.kind == SourceKind::kImages)
      return static_cast<double>(numbers[static_cast<size_t>(index)] - numbers.front()) / info.fps;
    if (has_pts)
      return static_cast<double>(pts_sorted[static_cast<size_t>(index)] - pts_sorted.front()) *
             tb_s;
    return static_cast<double>(index) / info.fps;
  }

  // ---------------------------------------------------------------- reading
  void CheckIndex(int64_t index) const {
    if (index >= 0 && index < info.frame_count) return;
    std::string msg = "frame " + std::to_string(index) + " is outside the video (frames 0.." +
                      std::to_string(info.frame_count - 1) + ")";
    if (info.truncated) {
      msg +=
          "; the file is truncated: it stops after frame " + std::to_string(info.frame_count - 1);
      if (info.declared_frames > 0)
        msg += " of the " + std::to_string(info.declared_frames) + " it declares";
      if (!packets.empty() && packets.back().pos >= 0)
        msg += " (last complete packet at byte " + std::to_string(packets.back().pos) + ")";
    }
    Fail(msg);
  }

  Frame ReadImage(int64_t index) {
    Frame f;
    f.index = index;
    f.time_s = TimeOf(index);
    const std::string& file = files[static_cast<size_t>(index)];
    if (opts.bgr) {
      f.bgr = cv::imread(file, cv::IMREAD_COLOR);
      if (!f.bgr.empty()) cv::cvtColor(f.bgr, f.gray, cv::COLOR_BGR2GRAY);
    } else {
      f.gray = cv::imread(file, cv::IMREAD_GRAYSCALE);
    }
    if (f.gray.empty() || f.gray.cols != info.width_px || f.gray.rows != info.height_px) {
      f.corrupt = true;
      f.gray = cv::Mat::zeros(info.height_px, info.width_px, CV_8UC1);
      if (opts.bgr) f.bgr = cv::Mat::zeros(info.height_px, info.width_px, CV_8UC3);
    }
    return f;
  }

  Frame Read(int64_t index) {
    CheckIndex(index);
    auto hit = cache.find(index);
    if (hit != cache.end()) {
      lru.splice(lru.begin(), lru, hit->second.it);
      return hit->second.frame;
    }
    if (info.kind == SourceKind::kImages) {
      Frame f = ReadImage(index);
      if (caching) Insert(f);
      return f;
    }
    return has_pts ? ReadIndexed(index) : ReadSequential(index);
  }

  int64_t KeyFor(int64_t index) const {
    const int64_t target_pts = pts_sorted[static_cast<size_t>(index)];
    int64_t k = last_key[static_cast<size_t>(decode_pos[static_cast<size_t>(index)])];
    while (k > 0 && packets[static_cast<size_t>(k)].pts > target_pts)
      k = last_key[static_cast<size_t>(k - 1)];
    return k;
  }

  Frame ReadIndexed(int64_t index) {
    if (IsGap(index)) {
      // Lost in the file: the previous decoded picture, flagged. The decoder cursor stays.
      Frame bad = MakeHeld(index);
      Keep(bad);
      return bad;
    }
    int64_t key = KeyFor(index);
    const bool can_continue =
        cursor_valid && index > last_out && key <= read_pos && last_out >= min_accept - 1;
    if (!can_continue) Reposition(key);
    skip_before = caching ? index - opts.cache_frames : index;
    for (int attempt = 0;; ++attempt) {
      bool produced_any = false;
      while (DecodeNextPicture()) {
        int64_t pts = av_frame->best_effort_timestamp;
        if (pts == AV_NOPTS_VALUE) pts = av_frame->pts;
        const int64_t f_index = FrameOfPts(pts);
        if (f_index < 0 || f_index < min_accept) continue;
        produced_any = true;
        if (f_index <= last_out) continue;  // already produced (should not happen)
        const cv::Mat before_gray = held_gray, before_bgr = held_bgr;
        Frame f = MakeFromPicture(f_index);
        last_out = f_index;
        Keep(f);
        if (f_index == index) return f;
        if (f_index > index) {
          // The target never came out of the decoder: damaged. Flag it, keep the cursor, and
          // show the previous picture (or this one when decoding just started here).
          if (!before_gray.empty()) {
            held_gray = before_gray;
            held_bgr = before_bgr;
          }
          Frame bad = MakeHeld(index);
          held_gray = f.gray;
          held_bgr = f.bgr;
          Keep(bad);
          return bad;
        }
      }
      // End of stream before the target.
      if (!produced_any && attempt == 0 && key > 0) {
        // Nothing decodable from this keyframe: try from the one before.
        key = last_key[static_cast<size_t>(key - 1)];
        Reposition(key);
        continue;
      }
      cursor_valid = false;
      Frame bad = MakeHeld(index);
      Keep(bad);
      return bad;
    }
  }

  Frame ReadSequential(int64_t index) {
    if (!cursor_valid || index <= last_out) Reposition(0);
    while (DecodeNextPicture()) {
      const int64_t f_index = last_out + 1;
      if (f_index >= info.frame_count) break;
      Frame f = MakeFromPicture(f_index);
      last_out = f_index;
      Keep(f);
      if (f_index == index) return f;
    }
    cursor_valid = false;
    Frame bad = MakeHeld(index);
    Keep(bad);
    return bad;
  }
};

std::vector<std::string> SourceNotes(const VideoInfo& info) {
  std::vector<std::string> notes;
  const auto list = [](const std::vector<std::string>& examples, int64_t count) {
    std::string s;
    for (const std::string& e : examples) s += (s.empty() ? "" : ", ") + e;
    if (count > static_cast<int64_t>(examples.size()))
      s += " and " + std::to_string(count - static_cast<int64_t>(examples.size())) + " more";
    return s;
  };
  if (info.rotation_deg != 0)
    notes.push_back(info.path + ": the display metadata asks for a " +
                    std::to_string(info.rotation_deg) +
                    " deg clockwise rotation; frames are analysed as stored (not rotated), so "
                    "boxes are in stored-frame pixels");
  if (info.ignored_files > 0)
    notes.push_back(
        info.path + ": skipped " + std::to_string(info.ignored_files) +
        (info.ignored_files == 1 ? " entry" : " entries") +
        " that are not numbered images: " + list(info.ignored_examples, info.ignored_files));
  if (info.unreadable_images > 0)
    notes.push_back(info.path + ": " + std::to_string(info.unreadable_images) +
                    (info.unreadable_images == 1
                         ? " image cannot be read, kept at its number as a decode_error frame: "
                         : " images cannot be read, kept at their numbers as decode_error "
                           "frames: ") +
                    list(info.unreadable_examples, info.unreadable_images));
  return notes;
}

VideoSource::VideoSource(const std::string& path, const VideoSourceOptions& opts)
    : impl_(std::make_unique<Impl>()) {
  impl_->opts = opts;
  impl_->Open(path);
}

VideoSource::~VideoSource() = default;

const VideoInfo& VideoSource::info() const {
  return impl_->info;
}

Frame VideoSource::Read(int64_t index) {
  return impl_->Read(index);
}

bool VideoSource::Next(Frame* frame) {
  Impl& d = *impl_;
  if (d.seq_next >= d.info.frame_count) return false;
  struct Restore {
    bool& flag;
    ~Restore() { flag = true; }
  } restore{d.caching};
  d.caching = false;
  *frame = d.Read(d.seq_next++);
  return true;
}

void VideoSource::Rewind(int64_t index) {
  impl_->seq_next = std::clamp<int64_t>(index, 0, impl_->info.frame_count);
}

int64_t VideoSource::CachedFrames() const {
  return static_cast<int64_t>(impl_->lru.size());
}

int64_t VideoSource::CachedBytes() const {
  return impl_->cache_bytes_used;
}

double VideoSource::TimeOf(int64_t index) const {
  impl_->CheckIndex(index);
  return impl_->TimeOf(index);
}

}  // namespace aw
