// data_test_util.h: synthetic demos, frames and scratch folders for the dataset tests.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "demogen/types.h"

namespace demogen::core::data::testing {

/// A scratch folder, unique to the test and the process, removed at the end.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& suffix = "") {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "demogen-data-";
    if (info != nullptr) name += std::string(info->test_suite_name()) + "-" + info->name() + "-";
    name += std::to_string(::getpid()) + suffix;
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// A frame whose pixels are a known function of (x, y, channel, demo, t).
inline uint8_t PixelValue(int x, int y, int c, int demo, int t) {
  return static_cast<uint8_t>((x * 3 + y * 5 + c * 70 + demo * 11 + t * 7) & 0xff);
}

inline Image MakeFrame(int width, int height, int demo, int t, int channels = 3) {
  Image image;
  image.width = width;
  image.height = height;
  image.channels = channels;
  image.pixels.resize(static_cast<size_t>(width) * height * channels);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      for (int c = 0; c < channels; ++c) {
        image.pixels[(static_cast<size_t>(y) * width + x) * channels + c] = PixelValue(x, y, c, demo, t);
      }
    }
  }
  return image;
}

/// The 39-D state and 4-D action of step t of a synthetic demo.
inline std::vector<double> MakeState(int demo, int t, int dim = 39) {
  std::vector<double> s(dim);
  for (int i = 0; i < dim; ++i) s[i] = demo * 100.0 + t + i * 0.001;
  return s;
}

inline std::vector<double> MakeAction(int demo, int t) {
  return {0.1 * (t % 10) - 0.5, -0.25 + 0.01 * demo, 0.125, t % 2 == 0 ? -1.0 : 1.0};
}

/// The sanitizer this test binary was built with ("AddressSanitizer", "ThreadSanitizer"), or
/// nullptr. A sanitizer's own memory (ASan's quarantine of freed blocks and shadow memory,
/// TSan's shadow) makes a process's RSS measure the sanitizer, not the code under test.
inline const char* SanitizerName() {
#if defined(__SANITIZE_ADDRESS__)
  return "AddressSanitizer";
#elif defined(__SANITIZE_THREAD__)
  return "ThreadSanitizer";
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  return "AddressSanitizer";
#elif __has_feature(thread_sanitizer)
  return "ThreadSanitizer";
#else
  return nullptr;
#endif
#else
  return nullptr;
#endif
}

/// Peak resident set size of this process in KiB (VmHWM), or -1.
inline long PeakRssKiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

/// Current resident set size of this process in KiB (VmRSS), or -1.
inline long RssKiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

/// Resets VmHWM to the current RSS (Linux >= 4.0); false when the kernel refuses.
inline bool ResetPeakRss() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
  clear.flush();
  return static_cast<bool>(clear);
}

/// The bytes of a file.
inline std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace demogen::core::data::testing
