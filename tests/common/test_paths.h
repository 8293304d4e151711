#pragma once
/** @file test_paths.h
 *  Where tests find the shared datasets, the built CLI and the peer (rnx2rtkp). A test that needs
 *  ../shared skips with a clear message when it is absent on a developer machine and fails in CI
 *  (CI is recognised by the CI environment variable; CI always has the data). */
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace gss::test {

inline std::string sharedDir() {
  if (const char* env = std::getenv("GSS_SHARED_DIR"); env && *env) return env;
  return GSS_SHARED_DIR;
}

inline bool runningInCi() {
  const char* ci = std::getenv("CI");
  return ci && *ci && std::string(ci) != "0" && std::string(ci) != "false";
}

/** Absolute path of a file under shared/datasets, or "" if the shared folder is missing. */
inline std::string datasetPath(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(sharedDir()) / "datasets" / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

inline std::string gssrtkExe() { return std::string(GSS_BINARY_DIR) + "/apps/gssrtk/gssrtk"; }
inline std::string sourceDir() { return GSS_SOURCE_DIR; }
inline std::string binaryDir() { return GSS_BINARY_DIR; }

inline bool haveRnx2rtkp() { return std::system("command -v rnx2rtkp >/dev/null 2>&1") == 0; }

}  // namespace gss::test

/** Use at the top of a test: the dataset file must exist (skip locally, fail in CI). */
#define GSS_REQUIRE_DATASET(var, relative)                                                                    \
  const std::string var = ::gss::test::datasetPath(relative);                                              \
  if (var.empty()) {                                                                                        \
    if (::gss::test::runningInCi()) FAIL() << "shared dataset missing in CI: " << ::gss::test::sharedDir() \
                                           << "/datasets/" << (relative);                                  \
    GTEST_SKIP() << "shared dataset not found: " << ::gss::test::sharedDir() << "/datasets/" << (relative)  \
                 << " (set GSS_SHARED_DIR)";                                                                \
  }

/** rnx2rtkp must be installed (skip locally, fail in CI where setup installs it). */
#define GSS_REQUIRE_RNX2RTKP()                                                          \
  if (!::gss::test::haveRnx2rtkp()) {                                                  \
    if (::gss::test::runningInCi()) FAIL() << "rnx2rtkp not installed in CI";         \
    GTEST_SKIP() << "rnx2rtkp not installed (apt-get install rtklib)";                \
  }
