#pragma once
// One headless Chromium for many pictures, driven by the DevTools protocol over a pipe
// (--remote-debugging-pipe: JSON messages ending in '\0' on file descriptors 3 and 4), so that
// `posture snapshot` starts the browser once instead of once per frame.
#include <sys/types.h>

#include <string>

#include <nlohmann/json.hpp>

namespace posture::cli {

class ChromiumSession {
 public:
  /// Starts `executable` headless with a viewport of width x height and a fresh profile in
  /// `profile_dir`. Throws std::runtime_error if it does not start or answer.
  ChromiumSession(const std::string& executable, int width, int height, const std::string& profile_dir);
  ~ChromiumSession();
  ChromiumSession(const ChromiumSession&) = delete;
  ChromiumSession& operator=(const ChromiumSession&) = delete;

  /// Opens `url` in the page and waits for its load event.
  void open(const std::string& url);
  /// Evaluates a JavaScript expression in the page (awaiting it if it is a promise) and returns its
  /// value. A thrown exception becomes std::runtime_error.
  nlohmann::json evaluate(const std::string& expression);
  /// The page's viewport as PNG bytes.
  std::string screenshot_png();

 private:
  nlohmann::json call(const std::string& method, const nlohmann::json& params, bool in_page = true);
  nlohmann::json wait_for(int id, const std::string& event);
  void close();

  pid_t pid_ = -1;
  int to_browser_ = -1, from_browser_ = -1;
  std::string buffer_;
  int next_id_ = 1;
  std::string session_;
  std::string executable_;
  bool load_fired_ = false;
  int timeout_ms_ = 120000;
};

/// Standard base64 (as the DevTools protocol sends binary data) to bytes.
std::string decode_base64(const std::string& text);

}  // namespace posture::cli
