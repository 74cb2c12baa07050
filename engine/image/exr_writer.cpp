#include "engine/image/exr_writer.hpp"

#include <exception>
#include <filesystem>
#include <set>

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

#include "engine/image/atomic_write.hpp"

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

void setExrWriterThreads(int threads) { Imf::setGlobalThreadCount(threads < 0 ? 0 : threads); }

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
  try {
    Imf::Header header(int(frame.width), int(frame.height));
    static constexpr Imf::Compression kCompression[] = {Imf::NO_COMPRESSION, Imf::RLE_COMPRESSION,
                                                        Imf::ZIPS_COMPRESSION, Imf::ZIP_COMPRESSION,
                                                        Imf::PIZ_COMPRESSION};
    header.compression() = kCompression[static_cast<size_t>(frame.compression)];
    if (frame.zipLevel >= 1 && frame.zipLevel <= 9) header.zipCompressionLevel() = frame.zipLevel;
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
