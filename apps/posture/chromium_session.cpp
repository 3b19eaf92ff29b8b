// Headless Chromium over the DevTools pipe (see chromium_session.hpp).
#include "chromium_session.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

namespace posture::cli {

using nlohmann::json;

std::string decode_base64(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  out.reserve(text.size() * 3 / 4);
  unsigned bits = 0;
  int count = 0;
  for (char c : text) {
    const int v = value(c);
    if (v < 0) continue;  // padding, line breaks
    bits = (bits << 6) | static_cast<unsigned>(v);
    count += 6;
    if (count >= 8) {
      count -= 8;
      out.push_back(static_cast<char>((bits >> count) & 0xFF));
    }
  }
  return out;
}

ChromiumSession::ChromiumSession(const std::string& executable, int width, int height, const std::string& profile_dir)
    : executable_(executable) {
  ::signal(SIGPIPE, SIG_IGN);  // a browser that died is reported by write(), not by a signal
  int commands[2], answers[2];
  if (::pipe(commands) != 0) throw std::runtime_error("cannot create a pipe for chromium");
  if (::pipe(answers) != 0) {
    ::close(commands[0]);
    ::close(commands[1]);
    throw std::runtime_error("cannot create a pipe for chromium");
  }
  std::vector<std::string> argv = {executable,
                                   "--headless",
                                   "--no-sandbox",
                                   "--use-angle=swiftshader",
                                   "--enable-unsafe-swiftshader",
                                   "--hide-scrollbars",
                                   "--no-first-run",
                                   "--no-default-browser-check",
                                   "--mute-audio",
                                   "--remote-debugging-pipe",
                                   "--user-data-dir=" + profile_dir,
                                   "--window-size=" + std::to_string(width) + "," + std::to_string(height),
                                   "about:blank"};
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error("cannot start chromium (fork failed)");
  if (pid_ == 0) {
    // The browser reads commands on fd 3 and writes answers on fd 4. Move the pipe ends out of the
    // way first, since they may themselves be 3 or 4.
    const int in = ::fcntl(commands[0], F_DUPFD, 10);
    const int out = ::fcntl(answers[1], F_DUPFD, 10);
    ::dup2(in, 3);
    ::dup2(out, 4);
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, STDIN_FILENO);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
    for (int fd = 5; fd < 1024; ++fd) ::close(fd);
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::close(commands[0]);
  ::close(answers[1]);
  to_browser_ = commands[1];
  from_browser_ = answers[0];
  ::fcntl(to_browser_, F_SETFD, FD_CLOEXEC);
  ::fcntl(from_browser_, F_SETFD, FD_CLOEXEC);
  try {
    const json target = call("Target.createTarget", {{"url", "about:blank"}}, false);
    const json attached =
        call("Target.attachToTarget", {{"targetId", target.at("targetId")}, {"flatten", true}}, false);
    session_ = attached.at("sessionId").get<std::string>();
    call("Page.enable", json::object());
    call("Runtime.enable", json::object());
    call("Emulation.setDeviceMetricsOverride",
         {{"width", width}, {"height", height}, {"deviceScaleFactor", 1}, {"mobile", false}});
  } catch (...) {
    close();
    throw;
  }
}

ChromiumSession::~ChromiumSession() { close(); }

void ChromiumSession::close() {
  if (pid_ <= 0) return;
  if (to_browser_ >= 0) {
    try {
      const std::string msg = json{{"id", next_id_++}, {"method", "Browser.close"}}.dump() + std::string(1, '\0');
      [[maybe_unused]] const auto n = ::write(to_browser_, msg.data(), msg.size());
    } catch (...) {
    }
    ::close(to_browser_);
    to_browser_ = -1;
  }
  // Give it a few seconds to go, then end it (the process we started, by its id).
  int status = 0;
  for (int i = 0; i < 100; ++i) {
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  if (from_browser_ >= 0) {
    ::close(from_browser_);
    from_browser_ = -1;
  }
}

json ChromiumSession::call(const std::string& method, const json& params, bool in_page) {
  const int id = next_id_++;
  json msg = {{"id", id}, {"method", method}, {"params", params}};
  if (in_page) msg["sessionId"] = session_;
  const std::string text = msg.dump() + std::string(1, '\0');
  std::size_t sent = 0;
  while (sent < text.size()) {
    const ssize_t n = ::write(to_browser_, text.data() + sent, text.size() - sent);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error("chromium (" + executable_ + ") closed its DevTools pipe");
    sent += static_cast<std::size_t>(n);
  }
  return wait_for(id, "");
}

// Reads messages until the answer to `id` (id > 0) or the event `event` arrives.
json ChromiumSession::wait_for(int id, const std::string& event) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms_);
  while (true) {
    std::size_t end;
    while ((end = buffer_.find('\0')) != std::string::npos) {
      const json m = json::parse(buffer_.substr(0, end), nullptr, false);
      buffer_.erase(0, end + 1);
      if (m.is_discarded()) continue;
      if (m.contains("method") && m["method"] == "Page.loadEventFired") load_fired_ = true;
      if (!event.empty() && m.contains("method") && m["method"] == event) return m;
      if (id > 0 && m.contains("id") && m["id"] == id) {
        if (m.contains("error"))
          throw std::runtime_error("chromium: " + m["error"].value("message", std::string("DevTools error")));
        return m.value("result", json::object());
      }
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) throw std::runtime_error("chromium (" + executable_ + ") did not answer within 120 s");
    pollfd p{from_browser_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    char chunk[65536];
    const ssize_t n = ::read(from_browser_, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error("chromium (" + executable_ + ") exited while rendering");
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

void ChromiumSession::open(const std::string& url) {
  load_fired_ = false;
  const json r = call("Page.navigate", {{"url", url}});
  if (r.contains("errorText") && !r["errorText"].get<std::string>().empty())
    throw std::runtime_error("chromium could not open " + url + ": " + r["errorText"].get<std::string>());
  if (!load_fired_) wait_for(0, "Page.loadEventFired");
}

json ChromiumSession::evaluate(const std::string& expression) {
  const json r = call("Runtime.evaluate", {{"expression", expression}, {"awaitPromise", true}, {"returnByValue", true}});
  if (r.contains("exceptionDetails")) {
    const json& d = r["exceptionDetails"];
    std::string what = d.value("text", std::string("exception"));
    if (d.contains("exception") && d["exception"].contains("description"))
      what = d["exception"]["description"].get<std::string>();
    throw std::runtime_error("viewer page: " + what.substr(0, what.find('\n')));
  }
  return r.contains("result") && r["result"].contains("value") ? r["result"]["value"] : json();
}

std::string ChromiumSession::screenshot_png() {
  const json r = call("Page.captureScreenshot", {{"format", "png"}});
  return decode_base64(r.at("data").get<std::string>());
}

}  // namespace posture::cli
