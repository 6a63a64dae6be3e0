// The LCM integration tests' helpers: child processes (the drivers, graspflow run,
// graspflow-world) with their logs, and the latest messages on a channel.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "bus/bus.h"
#include "bus/signing.h"

namespace graspflow::testing {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

/// A child process: argv[0] is the executable's path; stdout and stderr go to `log`.
class Process {
 public:
  Process(std::vector<std::string> argv, std::string log) : argv_(std::move(argv)), log_(std::move(log)) { start(); }
  ~Process() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  void start() {
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> args;
      for (auto& a : argv_) args.push_back(a.data());
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
  }
  void signal(int sig) { ::kill(pid_, sig); }
  /// True while the process has not exited.
  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) != pid_) return true;
    pid_ = -1;
    exit_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return false;
  }
  int exit_status() const { return exit_; }
  /// The exit status, or -1 if it has not exited within `limit` (then it is killed).
  int wait(std::chrono::milliseconds limit) {
    const auto end = Clock::now() + limit;
    int status = 0;
    while (Clock::now() < end) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(10ms);
    }
    return -1;
  }
  std::string log_text() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  std::vector<std::string> argv_;
  std::string log_;
  pid_t pid_ = -1;
  int exit_ = -1;
};

/// The latest message seen on a channel, and how many came.
template <class Msg>
class Latest {
 public:
  Latest(bus::LcmBus& bus, const std::string& channel) {
    sub_ = bus.subscribe<Msg>(channel, [this](const Msg& m, const bus::LcmBus::Received&) {
      std::lock_guard lock(mutex_);
      all_.push_back(m);
    });
  }
  std::optional<Msg> last() const {
    std::lock_guard lock(mutex_);
    if (all_.empty()) return std::nullopt;
    return all_.back();
  }
  std::vector<Msg> all() const {
    std::lock_guard lock(mutex_);
    return all_;
  }
  size_t count() const {
    std::lock_guard lock(mutex_);
    return all_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Msg> all_;
  bus::LcmBus::Subscription sub_;
};

/// What each integration test starts from: its own folder, its own LCM port (tests that run at
/// once stay apart) with a receive buffer that holds a burst (the kernel's default, 208 KiB,
/// drops image fragments and fuzz packets), a fresh key in the folder, and the bus on that port.
class ScratchTest : public ::testing::Test {
 protected:
  /// `recv_buf_bytes`: the LCM receive buffer on every socket of the test's URL (the kernel
  /// caps it at net.core.rmem_max, which tools/lcm-loopback raises to 32 MiB).
  explicit ScratchTest(std::string name, int recv_buf_bytes = 4 << 20)
      : name_(std::move(name)), recv_buf_bytes_(recv_buf_bytes) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / (name_ + "_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    url_ = "udpm://239.255.76.67:" + std::to_string(20000 + getpid() % 30000) + "?ttl=0&recv_buf_size=" +
           std::to_string(recv_buf_bytes_);
    key_path_ = (dir_ / "test.key").string();
    std::ofstream(key_path_) << *bus::CommandKey::generate_file_text();
    auto key = bus::CommandKey::load(key_path_);
    ASSERT_TRUE(key) << key.message();
    key_ = std::move(*key);
    auto bus = bus::LcmBus::open(url_);
    ASSERT_TRUE(bus) << bus.message() << " (tools/lcm-loopback sets up multicast on lo)";
    bus_ = *bus;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string name_;
  int recv_buf_bytes_;
  std::filesystem::path dir_;
  std::string url_, key_path_;
  std::optional<bus::CommandKey> key_;
  std::shared_ptr<bus::LcmBus> bus_;
};

}  // namespace graspflow::testing
