// expander-openai: a client of one OpenAI-compatible chat-completions endpoint, over libcurl.
//
// Complete() POSTs {model, messages, temperature, max_tokens[, seed][, response_format]} to
// <endpoint>/chat/completions and returns choices[0].message.content. Connection errors,
// timeouts, HTTP 429 and 5xx are retried with exponential backoff (capped; a Retry-After
// header is honoured up to its own cap); other 4xx are not. The API key is read from the
// environment at each call and appears in no log line and no error.
#pragma once

#include <curl/curl.h>

#include <mutex>
#include <string>
#include <vector>

#include "demogen/logger.h"
#include "demogen/status.h"
#include "openai_config.h"

namespace demogen::expander_openai {

/// One turn of a chat.
struct ChatMessage {
  std::string role;  // "system", "user", "assistant"
  std::string content;
};

/// The assistant's answer to one request.
struct ChatReply {
  std::string content;
  std::string finish_reason;  // "stop", "length", ... ("" when the server gives none)
  int attempts = 0;           // HTTP requests it took
};

/// Talks to the endpoint of a config. Not copyable or movable. Calls are serialised by a
/// mutex; the libcurl handle is created on the first call, never in the constructor.
class ChatClient {
 public:
  ChatClient(OpenAiExpanderConfig config, Logger& logger);
  ~ChatClient();
  ChatClient(const ChatClient&) = delete;
  ChatClient& operator=(const ChatClient&) = delete;

  /// Sends `messages` and returns the reply. Unavailable when the server cannot be reached,
  /// times out or keeps answering 429/5xx through every retry; FailedPrecondition for 401,
  /// 403 (the key), 404 (endpoint or model) and 3xx (redirects are not followed);
  /// InvalidArgument for other 4xx and for a body that is not a chat completion.
  Expected<ChatReply> Complete(const std::vector<ChatMessage>& messages);

  /// The request URL as shown in messages (any user:password@ removed).
  const std::string& shown_url() const { return shown_url_; }

 private:
  struct Attempt;
  // one POST of `body`; transport errors are in the result, not thrown
  Attempt PostOnce(const std::string& body, const std::string& key);
  // the Status of a non-2xx answer after `attempts` requests
  Status HttpError(const Attempt& attempt, int attempts, const std::string& key) const;
  // choices[0].message.content of a 2xx answer
  Expected<ChatReply> ParseCompletion(const Attempt& attempt, const std::string& key) const;
  // `text` with the key and any endpoint password replaced by "[redacted]"
  std::string Redact(std::string text, const std::string& key) const;

  const OpenAiExpanderConfig config_;
  Logger& logger_;
  std::string url_;        // <endpoint>/chat/completions
  std::string shown_url_;  // url_ without credentials
  std::string userinfo_;   // "user:password" of the endpoint, redacted from messages
  std::mutex mutex_;
  CURL* curl_ = nullptr;
};

}  // namespace demogen::expander_openai
