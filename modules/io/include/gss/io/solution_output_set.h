#pragma once
/** @file solution_output_set.h
 *  Every output of one run, fed from the same records: `gssrtk solve --out A --out B ...`.
 *  The headers are written at the first writable record, so that a run without a stated origin
 *  can take the first solution as the origin of the local frame ("first solution"). commitAll()
 *  finishes every file first and renames them only when all finished; if a rename fails, the
 *  outputs already renamed are removed again: a run leaves all of its outputs or none. */
#include <memory>
#include <string>
#include <vector>

#include "gss/io/solution_writer.h"

namespace gss::io {

class SolutionOutputSet {
 public:
  void add(std::unique_ptr<SolutionWriter> writer) { writers_.push_back(std::move(writer)); }
  /** The header of every output; meta.origin_ecef_m may be left empty (see above). */
  void setMeta(SolutionMeta meta) { meta_ = std::move(meta); }
  /** Writes the record to every output; false (nothing written) when isWritableRecord rejects it. */
  bool write(const PosRecord& r);
  /** Finishes and publishes every output; throws gnss::InputError (nothing left behind) on failure. */
  void commitAll();

  std::size_t recordsWritten() const { return written_; }
  std::size_t size() const { return writers_.size(); }
  /** The origin actually used (after the first record). */
  const SolutionMeta& meta() const { return meta_; }

 private:
  void writeHeaders();
  std::vector<std::unique_ptr<SolutionWriter>> writers_;
  SolutionMeta meta_;
  bool headersWritten_ = false;
  std::size_t written_ = 0;
};

}  // namespace gss::io
