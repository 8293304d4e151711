#pragma once
/** @file solution_writer.h
 *  The interface of every solution output (RTKLIB .pos xyz/llh, CSV, TUM, KML, GeoJSON, NMEA, and
 *  the MRPT rawlog / CPose3DInterpolator writers of the obs plugin):
 *    writeHeader(meta) once, write(record) per epoch, then commit() = finish() + publish().
 *  A writer writes under a temporary name; destroyed before publish() it leaves nothing behind.
 *  write() returns false (and writes nothing) for a record that isWritableRecord() rejects, so no
 *  output ever holds NaN. finish() completes the temporary file (footer, flush, close) and
 *  publish() renames it, so that a set of outputs can be finished first and published only when
 *  all of them succeeded (SolutionOutputSet). */
#include <cstddef>
#include <string>

#include "gss/io/solution_record.h"
#include "gss/io/staged_file.h"

namespace gss::io {

class SolutionWriter {
 public:
  virtual ~SolutionWriter() = default;
  virtual void writeHeader(const SolutionMeta& meta) = 0;
  /** Writes one epoch; false (nothing written) for a record with non-finite values. */
  virtual bool write(const PosRecord& r) = 0;
  /** Completes the temporary file; throws gnss::InputError on an I/O failure. */
  virtual void finish() = 0;
  /** Renames the finished temporary file to path(); throws gnss::InputError. */
  virtual void publish() = 0;
  void commit() {
    finish();
    publish();
  }
  virtual const std::string& path() const = 0;
  virtual std::size_t recordsWritten() const = 0;
  virtual std::size_t recordsRejected() const = 0;
};

/** A text output: subclasses append the header, one record and the footer to a string; this class
 *  checks records, keeps the counters and stages the file. The line buffer is reused: no heap
 *  allocation per epoch once it has grown. */
class TextSolutionWriter : public SolutionWriter {
 public:
  /** Creates the temporary file; throws gnss::InputError when it cannot. */
  explicit TextSolutionWriter(std::string path);
  void writeHeader(const SolutionMeta& meta) final;
  bool write(const PosRecord& r) final;
  void finish() final;
  void publish() final { file_.publish(); }
  /** Closes and deletes the temporary file. */
  void discard() { file_.discard(); }
  const std::string& path() const final { return file_.path(); }
  std::size_t recordsWritten() const final { return records_; }
  std::size_t recordsRejected() const final { return rejected_; }

 protected:
  virtual void appendHeader(const SolutionMeta& meta, std::string& out) = 0;
  /** Appends the record (it passed isWritableRecord); false: a derived value is not finite, skip. */
  virtual bool appendRecord(const PosRecord& r, std::string& out) = 0;
  virtual void appendFooter(std::string& /*out*/) {}

 private:
  StagedFile file_;
  std::string text_;
  std::size_t records_ = 0, rejected_ = 0;
  bool finished_ = false;
};

}  // namespace gss::io
