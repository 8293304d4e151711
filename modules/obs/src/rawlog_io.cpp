#include "gss/obs/rawlog_io.h"

#include <mrpt/core/initializer.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/serialization/CArchive.h>

#include <zlib.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "gss/gnss/error.h"
#include "gss/obs/CObservationGnssHeader.h"
#include "gss/obs/CObservationGnssNav.h"
#include "gss/obs/CObservationGnssRaw.h"

namespace gss::obs {

void registerGssObsClasses() {
  mrpt::rtti::registerClass(CLASS_ID(CObservationGnssRaw));
  mrpt::rtti::registerClass(CLASS_ID(CObservationGnssNav));
  mrpt::rtti::registerClass(CLASS_ID(CObservationGnssHeader));
}

// Runs when libgss_obs.so is loaded, e.g. as `rawlog-edit -p` / `RawLogViewer -l` plugin.
MRPT_INITIALIZER(gss_obs_register_classes) { registerGssObsClasses(); }

// ---- writer -------------------------------------------------------------------------------------

struct RawlogWriter::Impl {
  mrpt::io::CFileGZOutputStream stream;
  std::optional<mrpt::serialization::CArchiveStreamBase<mrpt::io::CFileGZOutputStream>> archive;
};

RawlogWriter::RawlogWriter(const std::string& path, int compressionLevel)
    : impl_(std::make_unique<Impl>()), path_(path), tmpPath_(path + ".tmp") {
  std::string error;
  if (!impl_->stream.open(tmpPath_, compressionLevel, error))
    throw std::runtime_error("cannot create " + tmpPath_ + ": " + error);
  impl_->archive.emplace(impl_->stream);
}

RawlogWriter::~RawlogWriter() {
  if (!impl_) return;
  impl_->archive.reset();
  impl_->stream.close();
  std::error_code ec;
  std::filesystem::remove(tmpPath_, ec);
}

void RawlogWriter::write(const mrpt::serialization::CSerializable& object) {
  if (!impl_) throw std::runtime_error("write to a closed rawlog " + path_);
  impl_->archive->WriteObject(object);
  ++objectsWritten_;
}

void RawlogWriter::close() {
  if (!impl_) return;
  impl_->archive.reset();
  impl_->stream.close();
  impl_.reset();
  std::error_code ec;
  std::filesystem::rename(tmpPath_, path_, ec);
  if (ec) {
    std::filesystem::remove(tmpPath_, ec);
    throw std::runtime_error("cannot rename " + tmpPath_ + " to " + path_ + ": " + ec.message());
  }
}

// ---- reader -------------------------------------------------------------------------------------

/** A CArchive reading a gzip (or plain) file through zlib directly rather than through
 *  CFileGZInputStream, because zlib tells apart a gzip stream that ended cleanly from one that
 *  was cut (Z_BUF_ERROR): a file truncated exactly between two objects is still reported. */
class GzInputArchive final : public mrpt::serialization::CArchive {
 public:
  explicit GzInputArchive(gzFile f) : f_(f) {}
  ~GzInputArchive() override { gzclose(f_); }
  /** True when the compressed stream ended before its gzip trailer. */
  bool streamCutShort() const {
    int err = Z_OK;
    gzerror(f_, &err);
    return err == Z_BUF_ERROR;
  }

 protected:
  size_t write(const void*, size_t) override { throw std::runtime_error("rawlog reader cannot write"); }
  size_t read(void* buf, size_t len) override {
    const int n = gzread(f_, buf, unsigned(len));
    if (n < 0) {
      int err = Z_OK;
      throw std::runtime_error(std::string("decompression error: ") + gzerror(f_, &err));
    }
    return size_t(n);
  }

 private:
  gzFile f_;
};

struct RawlogReader::Impl {
  std::unique_ptr<GzInputArchive> archive;
};

namespace {
/** The innermost message of an MRPT exception text, which nests the original exception under
 *  "Original exception:" and adds "Message:", "Location:" and call-trace lines. */
std::string innermostMessage(const std::string& what) {
  std::string text = what;
  const std::string nested = "Original exception:\n";
  if (const auto at = text.rfind(nested); at != std::string::npos) text = text.substr(at + nested.size());
  const std::string tag = "Message:";
  if (const auto m = text.find(tag); m != std::string::npos) text = text.substr(m + tag.size());
  const auto begin = text.find_first_not_of(' ');
  text = begin == std::string::npos ? std::string() : text.substr(begin);
  return text.substr(0, text.find('\n'));
}

/** The MRPT message turned into what the user can act upon. */
std::string explainReadFailure(const std::string& what) {
  const std::string text = innermostMessage(what);
  if (what.find("not registered") != std::string::npos) {
    const auto a = what.find('\''), b = a == std::string::npos ? a : what.find('\'', a + 1);
    const std::string cls = b == std::string::npos ? std::string("?") : what.substr(a + 1, b - a - 1);
    return "object of unknown class '" + cls + "' (not registered: a newer gssrtk or another plugin wrote it)";
  }
  if (what.find("serialization version") != std::string::npos)
    return "object of a class version this build cannot read (" + text + ")";
  if (what.find("Cannot read requested number of bytes") != std::string::npos || what.find("EOF") != std::string::npos ||
      what.find("truncated") != std::string::npos)
    return "truncated file: the object ends before its data (" + text + ")";
  return "not a valid serialized object (" + text + ")";
}
}  // namespace

RawlogReader::RawlogReader(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
  registerGssObsClasses();
  if (!std::filesystem::is_regular_file(path)) throw gss::gnss::InputError(path, 0, "cannot open rawlog (no such file)");
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw gss::gnss::InputError(path, 0, "cannot open rawlog");
  gzbuffer(f, 1 << 17);
  impl_->archive = std::make_unique<GzInputArchive>(f);
}

RawlogReader::~RawlogReader() = default;

std::shared_ptr<mrpt::serialization::CSerializable> RawlogReader::next() {
  try {
    auto object = impl_->archive->ReadObject();
    if (!object) throw std::runtime_error("null object");
    ++objectsRead_;
    return object;
  } catch (const mrpt::serialization::CExceptionEOF&) {
    if (impl_->archive->streamCutShort())  // between two objects, but the gzip stream is cut
      throw gss::gnss::InputError(path_, 0, "truncated file: the compressed stream ends early, after " +
                                                std::to_string(objectsRead_) + " complete objects");
    return nullptr;  // a clean end of file
  } catch (const std::exception& e) {
    if (std::getenv("GSS_DEBUG_RAWLOG")) std::fprintf(stderr, "%s\n", e.what());
    throw gss::gnss::InputError(path_, 0,
                                "object " + std::to_string(objectsRead_ + 1) + ": " + explainReadFailure(e.what()) + "; " +
                                    std::to_string(objectsRead_) + " objects were read before it");
  }
}

}  // namespace gss::obs
