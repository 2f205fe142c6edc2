#include "render/video_writer.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>

namespace bpm2d {
namespace {

std::string av_error(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, buf, sizeof(buf));
  return buf;
}

}  // namespace

struct VideoWriter::Impl {
  std::filesystem::path path, tmp;
  int w = 0, h = 0, fps = 0;
  AVFormatContext* fmt = nullptr;
  AVCodecContext* enc = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* sws = nullptr;
  std::int64_t next_pts = 0;
  int frames = 0;
  bool closed = false;
  bool header_written = false;
  std::string encoder;

  [[noreturn]] void fail(const std::string& what, int code) const {
    throw std::runtime_error("VideoWriter: " + path.string() + ": " + what +
                             (code < 0 ? ": " + av_error(code) : std::string()));
  }

  void release() {
    sws_freeContext(sws);
    sws = nullptr;
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&enc);
    if (fmt) {
      if (fmt->pb) avio_closep(&fmt->pb);
      avformat_free_context(fmt);
      fmt = nullptr;
    }
  }

  // Moves every packet the encoder has ready into the muxer.
  void drain() {
    while (true) {
      int rc = avcodec_receive_packet(enc, packet);
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      if (rc < 0) fail("encoding failed", rc);
      // FFmpeg 5.1's encoders leave durations at 0; the MP4 muxer then gets the last sample's
      // duration (and so the file's) wrong. One frame lasts one tick of the 1/fps time base.
      packet->duration = 1;
      av_packet_rescale_ts(packet, enc->time_base, stream->time_base);
      packet->stream_index = stream->index;
      rc = av_interleaved_write_frame(fmt, packet);  // takes ownership of the packet's data
      if (rc < 0) fail("writing a packet failed", rc);
    }
  }
};

VideoWriter::VideoWriter(const std::filesystem::path& path, int w, int h, int fps,
                         const VideoOptions& options)
    : impl_(std::make_unique<Impl>()) {
  // libx264 prints its configuration and statistics at AV_LOG_INFO for every file. Quieten
  // that once, but only if nobody has chosen a log level yet (INFO is FFmpeg's default).
  static std::once_flag quiet;
  std::call_once(quiet, [] {
    if (av_log_get_level() == AV_LOG_INFO) av_log_set_level(AV_LOG_WARNING);
  });
  Impl& m = *impl_;
  m.path = path;
  m.tmp = path;
  m.tmp += ".tmp";
  m.w = w;
  m.h = h;
  m.fps = fps;
  if (w <= 0 || h <= 0 || (w % 2) || (h % 2)) {
    throw std::invalid_argument("VideoWriter: " + path.string() + ": frame size " + std::to_string(w) + "x" +
                                std::to_string(h) + " must be positive and even (yuv420p)");
  }
  if (fps <= 0) {
    throw std::invalid_argument("VideoWriter: " + path.string() + ": fps must be positive");
  }
  try {
    // The muxer is named explicitly because the ".tmp" suffix hides the format from the name.
    int rc = avformat_alloc_output_context2(&m.fmt, nullptr, "mp4", m.tmp.c_str());
    if (rc < 0 || !m.fmt) m.fail("cannot create the MP4 muxer", rc);
    const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
    if (!codec) codec = avcodec_find_encoder(AV_CODEC_ID_H264);
    if (!codec) m.fail("no H.264 encoder in this libavcodec", 0);
    m.encoder = codec->name;
    m.stream = avformat_new_stream(m.fmt, nullptr);
    if (!m.stream) m.fail("cannot create a stream", 0);
    m.enc = avcodec_alloc_context3(codec);
    if (!m.enc) m.fail("cannot allocate the encoder", 0);
    m.enc->width = w;
    m.enc->height = h;
    m.enc->pix_fmt = AV_PIX_FMT_YUV420P;
    m.enc->time_base = AVRational{1, fps};
    m.enc->framerate = AVRational{fps, 1};
    m.enc->gop_size = 2 * fps;
    // Tag what swscale produces below: BT.709 matrix, limited range.
    m.enc->color_primaries = AVCOL_PRI_BT709;
    m.enc->color_trc = AVCOL_TRC_BT709;
    m.enc->colorspace = AVCOL_SPC_BT709;
    m.enc->color_range = AVCOL_RANGE_MPEG;
    if (m.encoder == "libx264") {
      av_opt_set(m.enc->priv_data, "preset", options.preset.c_str(), 0);
      av_opt_set(m.enc->priv_data, "crf", std::to_string(options.crf).c_str(), 0);
    } else {
      m.enc->bit_rate = static_cast<std::int64_t>(w) * h * fps / 8;  // ~0.125 bit per pixel
    }
    if (m.fmt->oformat->flags & AVFMT_GLOBALHEADER) m.enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    rc = avcodec_open2(m.enc, codec, nullptr);
    if (rc < 0) m.fail("cannot open encoder " + m.encoder, rc);
    rc = avcodec_parameters_from_context(m.stream->codecpar, m.enc);
    if (rc < 0) m.fail("cannot copy encoder parameters", rc);
    m.stream->time_base = m.enc->time_base;
    m.stream->avg_frame_rate = m.enc->framerate;

    m.frame = av_frame_alloc();
    m.packet = av_packet_alloc();
    if (!m.frame || !m.packet) m.fail("out of memory", 0);
    m.frame->format = AV_PIX_FMT_YUV420P;
    m.frame->width = w;
    m.frame->height = h;
    m.frame->color_primaries = AVCOL_PRI_BT709;
    m.frame->color_trc = AVCOL_TRC_BT709;
    m.frame->colorspace = AVCOL_SPC_BT709;
    m.frame->color_range = AVCOL_RANGE_MPEG;
    rc = av_frame_get_buffer(m.frame, 0);
    if (rc < 0) m.fail("cannot allocate a frame", rc);

    m.sws = sws_getContext(w, h, AV_PIX_FMT_RGB24, w, h, AV_PIX_FMT_YUV420P, SWS_BILINEAR, nullptr, nullptr,
                           nullptr);
    if (!m.sws) m.fail("cannot create the RGB -> yuv420p converter", 0);
    // Full-range RGB in, BT.709 limited-range YUV out, matching the stream's colour tags.
    const int* bt709 = sws_getCoefficients(SWS_CS_ITU709);
    sws_setColorspaceDetails(m.sws, bt709, 1, bt709, 0, 0, 1 << 16, 1 << 16);

    rc = avio_open(&m.fmt->pb, m.tmp.c_str(), AVIO_FLAG_WRITE);
    if (rc < 0) m.fail("cannot open " + m.tmp.string() + " for writing", rc);
    rc = avformat_write_header(m.fmt, nullptr);
    if (rc < 0) m.fail("cannot write the MP4 header", rc);
    m.header_written = true;
  } catch (...) {
    m.release();
    std::error_code ec;
    std::filesystem::remove(m.tmp, ec);
    throw;
  }
}

VideoWriter::~VideoWriter() {
  if (!impl_ || impl_->closed) return;
  try {
    close();
  } catch (...) {
    impl_->release();
    std::error_code ec;
    std::filesystem::remove(impl_->tmp, ec);
  }
}

void VideoWriter::add_frame(const std::uint8_t* rgb) {
  Impl& m = *impl_;
  if (m.closed) throw std::logic_error("VideoWriter: " + m.path.string() + ": already closed");
  if (!rgb) throw std::invalid_argument("VideoWriter: " + m.path.string() + ": null frame");
  int rc = av_frame_make_writable(m.frame);  // the encoder may still hold the last buffer
  if (rc < 0) m.fail("cannot make the frame writable", rc);
  const std::uint8_t* src[1] = {rgb};
  const int src_stride[1] = {3 * m.w};
  sws_scale(m.sws, src, src_stride, 0, m.h, m.frame->data, m.frame->linesize);
  m.frame->pts = m.next_pts++;
  rc = avcodec_send_frame(m.enc, m.frame);
  if (rc < 0) m.fail("cannot send frame " + std::to_string(m.frames), rc);
  ++m.frames;
  m.drain();
}

void VideoWriter::close() {
  Impl& m = *impl_;
  if (m.closed) return;
  m.closed = true;
  try {
    int rc = avcodec_send_frame(m.enc, nullptr);  // enter draining mode
    if (rc < 0) m.fail("cannot flush the encoder", rc);
    m.drain();
    rc = av_write_trailer(m.fmt);
    if (rc < 0) m.fail("cannot write the MP4 trailer", rc);
    rc = avio_closep(&m.fmt->pb);
    if (rc < 0) m.fail("cannot close " + m.tmp.string(), rc);
  } catch (...) {
    m.release();
    std::error_code ec;
    std::filesystem::remove(m.tmp, ec);
    throw;
  }
  m.release();
  std::error_code ec;
  std::filesystem::rename(m.tmp, m.path, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(m.tmp, ec);
    throw std::runtime_error("VideoWriter: cannot rename " + m.tmp.string() + " to " + m.path.string() +
                             ": " + why);
  }
}

int VideoWriter::frames() const { return impl_->frames; }
const std::string& VideoWriter::encoder_name() const { return impl_->encoder; }

}  // namespace bpm2d
