#include "engine/image/exr_writer.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <filesystem>
#include <mutex>
#include <new>
#include <numeric>
#include <set>
#include <system_error>
#include <thread>
#include <utility>

#include <unistd.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfVecAttribute.h>
#include <OpenEXR/openexr.h>

#include "engine/image/atomic_write.hpp"
#include "engine/image/exr_zip_chunk.hpp"

namespace ar {

namespace {
constexpr const char* kCompressionNames[] = {"none", "rle", "zips", "zip", "piz"};
}

Result<ExrCompression> parseExrCompression(std::string_view name) {
  for (size_t i = 0; i < std::size(kCompressionNames); ++i)
    if (name == kCompressionNames[i]) return static_cast<ExrCompression>(i);
  return makeError(ErrorCode::InvalidArgument,
                   "EXR compression '" + std::string(name) + "' is not one of none, rle, zips, zip, piz (lossless)");
}

const char* exrCompressionName(ExrCompression c) { return kCompressionNames[static_cast<size_t>(c)]; }

namespace {
std::atomic<int> gWriterThreads{0};
}

void setExrWriterThreads(int threads) {
  gWriterThreads = threads < 0 ? 0 : threads;
  Imf::setGlobalThreadCount(gWriterThreads);
}

const ExrChannel* ExrFrame::channel(std::string_view name) const {
  for (const auto& c : channels)
    if (c.name == name) return &c;
  return nullptr;
}

const ExrAttribute* ExrFrame::attribute(std::string_view name) const {
  for (const auto& a : attributes)
    if (a.name == name) return &a;
  return nullptr;
}

namespace {

bool reservedAttribute(const std::string& n) {
  static const std::set<std::string> kReserved = {
      "channels", "compression", "dataWindow", "displayWindow", "lineOrder", "pixelAspectRatio",
      "screenWindowCenter", "screenWindowWidth", "tiles", "type", "name", "version", "chunkCount"};
  return kReserved.count(n) > 0;
}

Imath::M44f toImath(const glm::mat4& m) {
  Imath::M44f x;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) x[i][j] = m[i][j];
  return x;
}

glm::mat4 fromImath(const Imath::M44f& x) {
  glm::mat4 m;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m[i][j] = x[i][j];
  return m;
}

// OpenEXR's core library reports errors through this callback (by default it prints them),
// on the thread that made the failing call, while it holds the context's lock (so the callback
// cannot ask the context for its user data). Every core call is made by the writing thread,
// which points this at its message; the first message is kept for the Result.
thread_local std::string* tCoreMessage = nullptr;

void keepCoreError(exr_const_context_t, exr_result_t code, const char* msg) {
  if (tCoreMessage && tCoreMessage->empty()) *tCoreMessage = msg ? msg : exr_get_default_error_message(code);
}

struct CoreMessageScope {
  explicit CoreMessageScope(std::string* m) : previous(std::exchange(tCoreMessage, m)) {}
  ~CoreMessageScope() { tCoreMessage = previous; }
  std::string* previous;
};

struct CoreWriteContext {
  exr_context_t ctxt = nullptr;
  CoreWriteContext() = default;
  CoreWriteContext(const CoreWriteContext&) = delete;
  CoreWriteContext& operator=(const CoreWriteContext&) = delete;
  ~CoreWriteContext() {
    if (ctxt) exr_finish(&ctxt);
  }
};

// ZIP and ZIPS: the container through OpenEXR's core library, each chunk's pixel data encoded
// by ExrZipChunkEncoder on the writer threads (libdeflate instead of OpenEXR 3.1's zlib: the
// same format, a third less CPU per frame; docs/PERFORMANCE.md).
Result<void> writeZipFrame(const std::string& file, const std::string& path, const ExrFrame& frame) {
  std::string coreMessage;
  const auto fail = [&](exr_result_t rc) {
    return makeError(ErrorCode::IoError, "writing EXR '" + path + "' failed: " +
                                             (coreMessage.empty() ? exr_get_default_error_message(rc) : coreMessage));
  };
#define AR_EXR_TRY(call)                                 \
  do {                                                   \
    if (exr_result_t rc_ = (call); rc_ != EXR_ERR_SUCCESS) \
      return fail(rc_);                                  \
  } while (0)
  const bool zips = frame.compression == ExrCompression::Zips;
  const uint32_t w = frame.width, h = frame.height;
  std::vector<size_t> order(frame.channels.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return frame.channels[a].name < frame.channels[b].name; });

  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = &keepCoreError;
  CoreMessageScope scope(&coreMessage);
  CoreWriteContext ctx;
  AR_EXR_TRY(exr_start_write(&ctx.ctxt, file.c_str(), EXR_WRITE_FILE_DIRECTLY, &init));
  // Names over 31 bytes need the long-names flag of the version field (OpenEXR 1.7); set it only
  // then, as OpenEXR's C++ writer does, so that other files stay readable by old readers.
  bool longNames = false;
  for (const auto& c : frame.channels) longNames |= c.name.size() > 31;
  for (const auto& a : frame.attributes) longNames |= a.name.size() > 31;
  if (longNames) AR_EXR_TRY(exr_set_longname_support(ctx.ctxt, 1));
  int part = 0;
  AR_EXR_TRY(exr_add_part(ctx.ctxt, nullptr, EXR_STORAGE_SCANLINE, &part));
  AR_EXR_TRY(exr_initialize_required_attr_simple(ctx.ctxt, part, int32_t(w), int32_t(h),
                                                 zips ? EXR_COMPRESSION_ZIPS : EXR_COMPRESSION_ZIP));
  for (size_t i : order)
    AR_EXR_TRY(exr_add_channel(ctx.ctxt, part, frame.channels[i].name.c_str(), EXR_PIXEL_FLOAT,
                               EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1));
  for (const auto& a : frame.attributes) {
    const char* n = a.name.c_str();
    exr_result_t rc = EXR_ERR_SUCCESS;
    if (auto* str = std::get_if<std::string>(&a.value)) rc = exr_attr_set_string(ctx.ctxt, part, n, str->c_str());
    else if (auto* f = std::get_if<float>(&a.value)) rc = exr_attr_set_float(ctx.ctxt, part, n, *f);
    else if (auto* i = std::get_if<int>(&a.value)) rc = exr_attr_set_int(ctx.ctxt, part, n, *i);
    else if (auto* v = std::get_if<glm::vec3>(&a.value)) {
      exr_attr_v3f_t x{};
      x.x = v->x, x.y = v->y, x.z = v->z;
      rc = exr_attr_set_v3f(ctx.ctxt, part, n, &x);
    } else {
      const glm::mat4& m = std::get<glm::mat4>(a.value);
      exr_attr_m44f_t x{};  // Imath's M44f memory order: x[i][j] at 4i + j (see ExrAttributeValue)
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) x.m[4 * r + c] = m[r][c];
      rc = exr_attr_set_m44f(ctx.ctxt, part, n, &x);
    }
    AR_EXR_TRY(rc);
  }
  AR_EXR_TRY(exr_write_header(ctx.ctxt));
  // The chunks are packed in the order the file lists its channels; make sure it is ours.
  const exr_attr_chlist_t* list = nullptr;
  AR_EXR_TRY(exr_get_channels(ctx.ctxt, part, &list));
  if (!list || size_t(list->num_channels) != order.size())
    return makeError(ErrorCode::IoError, "writing EXR '" + path + "' failed: channel list not as written");
  std::vector<const float*> planes;
  for (size_t k = 0; k < order.size(); ++k) {
    if (frame.channels[order[k]].name != list->entries[k].name.str)
      return makeError(ErrorCode::IoError, "writing EXR '" + path + "' failed: channel order not as written");
    planes.push_back(frame.channels[order[k]].data.data());
  }

  const uint32_t lines = zips ? 1 : 16;  // OpenEXR's lines per chunk for ZIPS and ZIP
  const uint32_t chunks = (h + lines - 1) / lines;
  const int level = frame.zipLevel >= 1 && frame.zipLevel <= 9 ? frame.zipLevel : 6;  // 6: zlib's default
  const uint32_t threads = std::clamp<uint32_t>(uint32_t(std::max(1, gWriterThreads.load())), 1u, chunks);
  std::vector<detail::ExrZipChunkEncoder> encoders;
  for (uint32_t t = 0; t < threads; ++t) {
    auto e = detail::ExrZipChunkEncoder::create(level);
    if (!e) return e.error();
    encoders.push_back(std::move(*e));
  }
  std::vector<std::vector<uint8_t>> payload(chunks);
  std::atomic<uint32_t> next{0};
  std::atomic<bool> outOfMemory{false};
  // Nothing may leave a worker (an exception there would end the process, and one on this
  // thread would leave the workers unjoined): the scratch allocations are all that can throw.
  const auto encodeChunks = [&](detail::ExrZipChunkEncoder& enc) noexcept {
    try {
      for (uint32_t i; !outOfMemory && (i = next++) < chunks;)
        enc.encode(planes, w, i * lines, std::min(h, (i + 1) * lines), payload[i]);
    } catch (...) {
      outOfMemory = true;
    }
  };
  std::vector<std::thread> pool;
  for (uint32_t t = 1; t < threads; ++t) {
    try {
      pool.emplace_back(encodeChunks, std::ref(encoders[t]));
    } catch (const std::system_error&) {
      break;  // fewer threads: the calling thread and those started take the remaining chunks
    }
  }
  encodeChunks(encoders[0]);
  for (auto& t : pool) t.join();
  if (outOfMemory) return makeError(ErrorCode::OutOfMemory, "writing EXR '" + path + "': out of memory");
  for (uint32_t i = 0; i < chunks; ++i) {
    AR_EXR_TRY(exr_write_scanline_chunk(ctx.ctxt, part, int(i * lines), payload[i].data(), payload[i].size()));
    std::vector<uint8_t>().swap(payload[i]);
  }
  AR_EXR_TRY(exr_finish(&ctx.ctxt));
#undef AR_EXR_TRY
  return {};
}

} // namespace

Result<void> writeExrFrame(const std::string& path, const ExrFrame& frame) {
  if (frame.width == 0 || frame.height == 0 || frame.width > 0x7fffffffu || frame.height > 0x7fffffffu)
    return makeError(ErrorCode::InvalidArgument, "EXR frame '" + path + "': empty or oversized shape");
  if (frame.channels.empty()) return makeError(ErrorCode::InvalidArgument, "EXR frame '" + path + "': no channel");
  const std::size_t n = std::size_t(frame.width) * frame.height;
  std::set<std::string> seen;
  for (const auto& c : frame.channels) {
    if (c.name.empty()) return makeError(ErrorCode::InvalidArgument, "EXR frame '" + path + "': empty channel name");
    if (!seen.insert(c.name).second)
      return makeError(ErrorCode::InvalidArgument, "EXR frame '" + path + "': duplicate channel '" + c.name + "'");
    if (c.data.size() != n)
      return makeError(ErrorCode::InvalidArgument, "EXR frame '" + path + "': channel '" + c.name + "' has " +
                                                       std::to_string(c.data.size()) + " samples, expected " +
                                                       std::to_string(n));
  }
  seen.clear();
  for (const auto& a : frame.attributes) {
    if (a.name.empty() || reservedAttribute(a.name))
      return makeError(ErrorCode::InvalidArgument,
                       "EXR frame '" + path + "': attribute name '" + a.name + "' is empty or reserved by OpenEXR");
    if (!seen.insert(a.name).second)
      return makeError(ErrorCode::InvalidArgument, "EXR frame '" + path + "': duplicate attribute '" + a.name + "'");
  }

  auto temp = createTempSibling(path);
  if (!temp) return temp.error();
  TempFile tf = *temp;
  ::close(tf.fd); // OpenEXR opens the file by name
  tf.fd = -1;
  if (frame.compression == ExrCompression::Zip || frame.compression == ExrCompression::Zips) {
    Result<void> r;
    try {
      r = writeZipFrame(tf.path, path, frame);
    } catch (const std::bad_alloc&) {
      r = makeError(ErrorCode::OutOfMemory, "writing EXR '" + path + "': out of memory");
    }
    if (!r) {
      discardTempFile(tf);
      return r.error();
    }
    return commitTempFile(tf, path);
  }
  try {
    Imf::Header header(int(frame.width), int(frame.height));
    static constexpr Imf::Compression kCompression[] = {Imf::NO_COMPRESSION, Imf::RLE_COMPRESSION,
                                                        Imf::ZIPS_COMPRESSION, Imf::ZIP_COMPRESSION,
                                                        Imf::PIZ_COMPRESSION};
    header.compression() = kCompression[static_cast<size_t>(frame.compression)];
    Imf::FrameBuffer fb;
    for (const auto& c : frame.channels) {
      header.channels().insert(c.name, Imf::Channel(Imf::FLOAT));
      fb.insert(c.name, Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(c.data.data())),
                                   sizeof(float), sizeof(float) * frame.width));
    }
    for (const auto& a : frame.attributes) {
      std::visit(
          [&](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::string>) header.insert(a.name, Imf::StringAttribute(v));
            else if constexpr (std::is_same_v<T, float>) header.insert(a.name, Imf::FloatAttribute(v));
            else if constexpr (std::is_same_v<T, int>) header.insert(a.name, Imf::IntAttribute(v));
            else if constexpr (std::is_same_v<T, glm::vec3>)
              header.insert(a.name, Imf::V3fAttribute(Imath::V3f(v.x, v.y, v.z)));
            else header.insert(a.name, Imf::M44fAttribute(toImath(v)));
          },
          a.value);
    }
    {
      Imf::OutputFile out(tf.path.c_str(), header);
      out.setFrameBuffer(fb);
      out.writePixels(int(frame.height));
    } // the destructor flushes and closes the file
  } catch (const std::exception& e) {
    discardTempFile(tf);
    return makeError(ErrorCode::IoError, "writing EXR '" + path + "' failed: " + e.what());
  }
  return commitTempFile(tf, path);
}

Result<ExrFrame> readExrFrame(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return makeError(ErrorCode::FileNotFound, "EXR file '" + path + "' does not exist");
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    const Imath::Box2i dw = header.dataWindow();
    const long w = long(dw.max.x) - dw.min.x + 1, h = long(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0) return makeError(ErrorCode::ParseError, "EXR '" + path + "' has an empty data window");
    if (static_cast<std::size_t>(w) * h > (std::size_t{1} << 28))
      return makeError(ErrorCode::OutOfMemory, "EXR '" + path + "' is too large");
    ExrFrame frame;
    frame.width = uint32_t(w);
    switch (header.compression()) {
      case Imf::NO_COMPRESSION: frame.compression = ExrCompression::None; break;
      case Imf::RLE_COMPRESSION: frame.compression = ExrCompression::Rle; break;
      case Imf::ZIPS_COMPRESSION: frame.compression = ExrCompression::Zips; break;
      case Imf::PIZ_COMPRESSION: frame.compression = ExrCompression::Piz; break;
      default: frame.compression = ExrCompression::Zip; break;
    }
    frame.height = uint32_t(h);
    Imf::FrameBuffer fb;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
      if (it.channel().xSampling != 1 || it.channel().ySampling != 1)
        return makeError(ErrorCode::ParseError, "EXR '" + path + "': subsampled channel '" + it.name() + "'");
      frame.channels.push_back(ExrChannel{it.name(), std::vector<float>(std::size_t(w) * h)});
    }
    for (auto& c : frame.channels) {
      const std::size_t xs = sizeof(float), ys = xs * std::size_t(w);
      const intptr_t base = reinterpret_cast<intptr_t>(c.data.data()) - intptr_t(dw.min.x) * intptr_t(xs) -
                            intptr_t(dw.min.y) * intptr_t(ys);
      fb.insert(c.name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(base), xs, ys));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    for (auto it = header.begin(); it != header.end(); ++it) {
      const Imf::Attribute& attr = it.attribute();
      const std::string name = it.name();
      if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&attr)) frame.attributes.push_back({name, s->value()});
      else if (auto* f = dynamic_cast<const Imf::FloatAttribute*>(&attr)) frame.attributes.push_back({name, f->value()});
      else if (auto* i = dynamic_cast<const Imf::IntAttribute*>(&attr)) frame.attributes.push_back({name, i->value()});
      else if (auto* v = dynamic_cast<const Imf::V3fAttribute*>(&attr))
        frame.attributes.push_back({name, glm::vec3(v->value().x, v->value().y, v->value().z)});
      else if (auto* m = dynamic_cast<const Imf::M44fAttribute*>(&attr))
        frame.attributes.push_back({name, fromImath(m->value())});
    }
    return frame;
  } catch (const std::exception& e) {
    return makeError(ErrorCode::ParseError, "EXR '" + path + "' cannot be read: " + e.what());
  }
}

} // namespace ar
