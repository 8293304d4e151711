#pragma once
/** @file test_process.h
 *  Running the built CLI (or any command) from integration tests, and the small file helpers they
 *  all need: one copy for every test instead of one per file. */
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace gss::test {

struct CommandResult {
  int exitCode = -1;   ///< -1 when the command did not exit normally (signal, popen failure)
  std::string output;  ///< stdout and stderr interleaved
};

/** What runCommand() captures; stderr is discarded with StdoutOnly. */
enum class Capture { StdoutAndStderr, StdoutOnly };

/** Runs `command` through the shell, capturing stdout + stderr (or stdout only). */
inline CommandResult runCommand(const std::string& command, Capture capture = Capture::StdoutAndStderr) {
  CommandResult r;
  FILE* p = ::popen((command + (capture == Capture::StdoutOnly ? " 2>/dev/null" : " 2>&1")).c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.output.append(buf, n);
  const int status = ::pclose(p);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/** Single-quotes a path or argument for the shell. */
inline std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/** The number after "key": in a JSON text, following the keys one after the other (a crude but
 *  sufficient reader of `gssrtk eval --json`); NaN when a key is missing. */
inline double jsonNumber(const std::string& json, const std::vector<std::string>& path) {
  std::size_t at = 0;
  for (const std::string& k : path) {
    at = json.find("\"" + k + "\":", at);
    if (at == std::string::npos) return std::nan("");
    at += k.size() + 3;
  }
  return std::strtod(json.c_str() + at, nullptr);
}

/** `EXE eval --json --sol SOL --truth TRUTH`: fix rate [%], wrong fixes and 3-D RMS [m] of all
 *  epochs (NaN when the command failed or a key is missing). */
struct EvalSummary {
  double fixPct = std::nan(""), wrong = std::nan(""), rms3d_m = std::nan("");
};
inline EvalSummary evalAgainstTruth(const std::string& exe, const std::string& sol, const std::string& truth);

/** The --base-pos argument "x,y,z" from a base.xyz file (three ECEF numbers). */
inline std::string basePosArg(const std::string& file) {
  std::ifstream f(file);
  double x = 0, y = 0, z = 0;
  f >> x >> y >> z;
  std::ostringstream s;
  s.precision(12);
  s << x << "," << y << "," << z;
  return s.str();
}

inline std::string readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

inline void writeFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

/** A fresh (emptied) directory temp/<prefix>_<pid>/<name>, left in place for inspection. */
inline std::string freshDir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

/** A fresh directory under the temp folder, removed when the object goes out of scope. */
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline EvalSummary evalAgainstTruth(const std::string& exe, const std::string& sol, const std::string& truth) {
  const CommandResult r =
      runCommand(shellQuote(exe) + " eval --json --sol " + shellQuote(sol) + " --truth " + shellQuote(truth), Capture::StdoutOnly);
  EvalSummary e;
  if (r.exitCode != 0) return e;
  e.fixPct = jsonNumber(r.output, {"fix_rate_pct"});
  e.wrong = jsonNumber(r.output, {"wrong_fixes"});
  e.rms3d_m = jsonNumber(r.output, {"all", "spatial", "rms_m"});
  return e;
}

}  // namespace gss::test
