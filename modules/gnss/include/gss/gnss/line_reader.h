#pragma once
/** @file line_reader.h
 *  Streaming line sources for RINEX text: plain or gzip files (zlib reads both), and the
 *  auto-detecting opener that puts a Hatanaka (CRINEX) decoder in front when the file is compact
 *  RINEX. Memory is bounded by one line plus zlib's buffer. */
#include <cstddef>
#include <memory>
#include <string>

namespace gss::gnss {

/** A source of text lines (without the trailing newline or carriage return). */
class LineReader {
 public:
  virtual ~LineReader() = default;
  /** Next line into `line`; false at end of input. Throws InputError on a read error. */
  virtual bool getLine(std::string& line) = 0;
  /** 1-based number, in the file the user named, of the line last returned (for messages). */
  virtual std::size_t lineNumber() const = 0;
  /** The file name used in messages. */
  virtual const std::string& fileName() const = 0;
};

/** Reads a plain or gzip-compressed text file line by line. */
class FileLineReader final : public LineReader {
 public:
  /** Opens `path`; throws InputError (line 0) if it cannot be opened. */
  explicit FileLineReader(const std::string& path);
  ~FileLineReader() override;
  FileLineReader(const FileLineReader&) = delete;
  FileLineReader& operator=(const FileLineReader&) = delete;

  bool getLine(std::string& line) override;
  std::size_t lineNumber() const override { return line_; }
  const std::string& fileName() const override { return path_; }

 private:
  bool refill();
  std::string path_;
  void* gz_ = nullptr;  // gzFile
  std::size_t line_ = 0;
  std::unique_ptr<char[]> buf_;
  std::size_t bufLen_ = 0, bufPos_ = 0;
  bool eof_ = false;
};

/** Lines of an in-memory buffer (tests, fuzz targets, embedded data). The buffer must outlive it. */
class MemoryLineReader final : public LineReader {
 public:
  MemoryLineReader(const char* data, std::size_t size, std::string name = "<memory>")
      : data_(data), size_(size), name_(std::move(name)) {}
  bool getLine(std::string& line) override;
  std::size_t lineNumber() const override { return line_; }
  const std::string& fileName() const override { return name_; }

 private:
  const char* data_;
  std::size_t size_, pos_ = 0, line_ = 0;
  std::string name_;
};

/** Puts a Hatanaka decoder in front of `source` when its first line says compact RINEX. */
std::unique_ptr<LineReader> decodeIfCompact(std::unique_ptr<LineReader> source);

/** Opens a RINEX text file (plain, .gz, Hatanaka .crx/.YYd with or without .gz): detected from
 *  the content, not the name. Hatanaka input is decoded on the fly to RINEX lines. */
std::unique_ptr<LineReader> openRinexText(const std::string& path);

}  // namespace gss::gnss
