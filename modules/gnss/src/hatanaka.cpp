// Placeholder replaced by the Hatanaka implementation (work in progress in this session).
#include "gss/gnss/hatanaka.h"

#include "gss/gnss/error.h"

namespace gss::gnss {
struct CrxDecoder::State { std::unique_ptr<LineReader> src; };
CrxDecoder::CrxDecoder(std::unique_ptr<LineReader> src) : s_(new State{std::move(src)}) {}
CrxDecoder::~CrxDecoder() = default;
bool CrxDecoder::getLine(std::string&) { throw InputError(s_->src->fileName(), 0, "compact RINEX not supported yet"); }
std::size_t CrxDecoder::lineNumber() const { return s_->src->lineNumber(); }
const std::string& CrxDecoder::fileName() const { return s_->src->fileName(); }
}  // namespace gss::gnss
