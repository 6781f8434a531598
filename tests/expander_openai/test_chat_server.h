// A small HTTP/1.1 server on 127.0.0.1 that plays an OpenAI-compatible chat endpoint for
// tests: it records every request and answers each with what a handler returns (a canned
// completion, an HTTP error, or silence).
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace demogen::expander_openai::testing {

/// One request as the server received it.
struct RecordedRequest {
  std::string method;
  std::string path;
  std::map<std::string, std::string> headers;  // names in lower case
  std::string body;

  /// The body as JSON (null when it is not JSON).
  nlohmann::json Json() const;
  /// The header's value, "" when absent.
  std::string Header(const std::string& lower_name) const;
};

/// What the server answers one request with.
struct CannedResponse {
  int status = 200;
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
  bool hang = false;  // keep the connection open and never answer

  /// A chat completion whose choices[0].message.content is `content`.
  static CannedResponse Completion(const std::string& content, const std::string& finish_reason = "stop");
  /// An HTTP error with a JSON error body.
  static CannedResponse Error(int status, const std::string& message);
};

/// Serves on an ephemeral port from a thread until destroyed. Not copyable or movable.
class TestChatServer {
 public:
  /// Answers request number `index` (0-based) with `handler(request, index)`.
  using Handler = std::function<CannedResponse(const RecordedRequest& request, int index)>;

  explicit TestChatServer(Handler handler);
  ~TestChatServer();
  TestChatServer(const TestChatServer&) = delete;
  TestChatServer& operator=(const TestChatServer&) = delete;

  int port() const { return port_; }
  /// "http://127.0.0.1:<port>/v1"
  std::string endpoint() const;
  std::vector<RecordedRequest> requests() const;
  int request_count() const;

 private:
  void Serve();
  void HandleConnection(int fd);

  Handler handler_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::vector<RecordedRequest> requests_;
  std::vector<int> held_;  // connections left unanswered
  std::thread thread_;
};

/// A port on 127.0.0.1 that refuses connections: bound, never listening, for as long as the
/// object lives.
class RefusingPort {
 public:
  RefusingPort();
  ~RefusingPort();
  RefusingPort(const RefusingPort&) = delete;
  RefusingPort& operator=(const RefusingPort&) = delete;
  int port() const { return port_; }

 private:
  int fd_ = -1;
  int port_ = 0;
};

}  // namespace demogen::expander_openai::testing
