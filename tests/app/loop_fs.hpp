#pragma once
// A small ext4 file system in a loop-mounted image, for the "file system turns read-only" fault
// (tests/app/cli_fault_test.cpp). `mount -o remount,ro` cannot do it while the recorder has the
// database open for writing (the kernel refuses with EBUSY), and mode bits do not stop a file
// already open. What does is the kernel's own reaction to a failing disk: ext4 mounted
// errors=remount-ro turns read-only on an error, open files or not, and every later write fails
// with EROFS. /sys/fs/ext4/<dev>/trigger_fs_error raises such an error on purpose.
// Needs root, mkfs.ext4 (e2fsprogs, priority "required" in Debian 12) and a loop device;
// unavailable() says which is missing, for GTEST_SKIP.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace rigtwin::test {

/// Runs `argv` (looked up on PATH, no shell) with stdin, stdout and stderr on /dev/null; its
/// exit status, 127 if it could not be run.
inline int run_program(std::vector<std::string> argv) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 0);
    ::dup2(null, 1);
    ::dup2(null, 2);
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

class LoopExt4 {
 public:
  /// Formats `dir`/fs.img (`size_mib`) and mounts it read-write on `dir`/mnt.
  explicit LoopExt4(const std::filesystem::path& inDir, int inSizeMib = 32)
      : mImage(inDir / "fs.img"), mMount(inDir / "mnt") {
    if (::geteuid() != 0) {
      mUnavailable = "needs root (loop mount)";
      return;
    }
    std::filesystem::create_directories(mMount);
    { std::ofstream create(mImage, std::ios::binary); }
    std::filesystem::resize_file(mImage, static_cast<std::uintmax_t>(inSizeMib) << 20);
    if (run_program({"mkfs.ext4", "-q", "-F", mImage.string()}) != 0) {
      mUnavailable = "mkfs.ext4 (e2fsprogs) not found or failed";
      return;
    }
    if (!mount()) mUnavailable = "cannot loop-mount an ext4 image here (no loop device or no mount capability)";
  }
  ~LoopExt4() { unmount(); }
  LoopExt4(const LoopExt4&) = delete;
  LoopExt4& operator=(const LoopExt4&) = delete;

  [[nodiscard]] const std::string& unavailable() const noexcept { return mUnavailable; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return mMount; }

  /// The file system fails as on a disk error: read-only from now on, for every open file.
  [[nodiscard]] bool turn_read_only() const {
    std::ofstream trigger("/sys/fs/ext4/" + mDevice + "/trigger_fs_error");
    trigger << "rigtwin test: simulated disk error";
    trigger.close();
    return static_cast<bool>(trigger);
  }

  /// Writable again, as after a repair: unmounted and mounted anew (the journal is replayed).
  [[nodiscard]] bool remount_writable() {
    unmount();
    return mount();
  }

 private:
  bool mount() {
    if (run_program({"mount", "-o", "loop,errors=remount-ro", mImage.string(), mMount.string()}) != 0) return false;
    mMounted = true;
    // The loop device the image landed on names its ext4 folder in sysfs.
    std::ifstream mounts("/proc/self/mounts");
    for (std::string source, target, rest; mounts >> source >> target && std::getline(mounts, rest);) {
      if (target == mMount.string()) mDevice = std::filesystem::path(source).filename().string();
    }
    return !mDevice.empty();
  }
  void unmount() {
    // Lazily if still busy, so the test's folder is never removed through a live mount.
    if (mMounted && run_program({"umount", mMount.string()}) != 0) (void)run_program({"umount", "-l", mMount.string()});
    mMounted = false;
  }

  std::filesystem::path mImage;
  std::filesystem::path mMount;
  std::string mDevice;
  std::string mUnavailable;
  bool mMounted = false;
};

}  // namespace rigtwin::test
