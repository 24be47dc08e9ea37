#pragma once
// Atomic output folders: a run writes into a fresh temporary folder beside its --out and moves it into
// place only when it finishes, so --out never mixes files of two runs and a failed run leaves none.

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <system_error>

#include "toothprep/core/error.hpp"

namespace toothprep::cli {

/// The --out folder of one run. The constructor refuses a folder that exists and is not empty unless
/// `force` is set (and then only one that an earlier `toothprep plan` wrote: it holds `marker`), so no
/// file of an earlier run can survive next to the new ones. `path()` is where the run writes (a
/// temporary folder `.NAME.tmp-PID-K` beside the target); `commit()` replaces the target with it.
/// Without a commit (an exception), the temporary folder is removed, and with `force` the earlier
/// folder too.
class OutputDir {
 public:
  OutputDir(std::filesystem::path target, bool force, std::string option = "--out", std::string marker = "plan.json")
      : target_(std::move(target)), force_(force) {
    namespace fs = std::filesystem;
    if (target_.empty()) throw InputError(option + ": the output folder is empty");
    target_ = fs::absolute(target_).lexically_normal();
    if (target_.filename().empty()) target_ = target_.parent_path();
    std::error_code ec;
    if (fs::exists(target_, ec)) {
      if (!fs::is_directory(target_, ec)) throw InputError(option + " " + target_.string() + ": exists and is not a folder");
      std::size_t n = 0;
      std::string example;
      for (const auto& e : fs::directory_iterator(target_)) {
        if (n++ == 0) example = e.path().filename().string();
      }
      if (n > 0) {
        if (!force_)
          throw InputError(option + " " + target_.string() + ": the folder is not empty (" + std::to_string(n) + " entries, e.g. '" + example +
                           "'); give --force to replace it with this run's output, or choose another folder");
        if (!fs::exists(target_ / marker))
          throw InputError(option + " " + target_.string() + ": --force replaces only a folder an earlier run wrote (it has no " + marker +
                           "); refusing to delete it");
        replace_ = true;
      }
    }
    fs::create_directories(target_.parent_path());
    static std::atomic<int> counter{0};
    const std::string stem = "." + target_.filename().string();
    const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(counter++);
    tmp_ = target_.parent_path() / (stem + ".tmp-" + tag);
    old_ = target_.parent_path() / (stem + ".old-" + tag);
    fs::remove_all(tmp_);
    fs::create_directories(tmp_);
  }
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Where the run writes.
  const std::filesystem::path& path() const { return tmp_; }
  /// Where the output ends up.
  const std::filesystem::path& target() const { return target_; }

  /// Moves the run's folder into place, replacing the earlier one.
  void commit() {
    namespace fs = std::filesystem;
    if (committed_) return;
    if (fs::exists(target_)) fs::rename(target_, old_);
    fs::rename(tmp_, target_);
    committed_ = true;
    std::error_code ec;
    fs::remove_all(old_, ec);
  }

  ~OutputDir() {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!committed_) {
      fs::remove_all(tmp_, ec);
      if (replace_) fs::remove_all(target_, ec);   // no file of the earlier run survives a failed run
    }
  }

 private:
  std::filesystem::path target_, tmp_, old_;
  bool force_ = false, replace_ = false, committed_ = false;
};

}  // namespace toothprep::cli
