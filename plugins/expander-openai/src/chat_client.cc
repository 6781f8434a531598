// expander-openai: the chat-completions client (see chat_client.h).
#include "chat_client.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string_view>
#include <thread>
#include <utility>

#include <nlohmann/json.hpp>

#include "model_json.h"

namespace demogen::expander_openai {
namespace {

using nlohmann::json;

constexpr size_t kBodyQuoteLimit = 300;

// libcurl's global state, set up once per process (the library is never unloaded)
CURLcode InitCurlOnce() {
  static const CURLcode code = curl_global_init(CURL_GLOBAL_DEFAULT);
  return code;
}

size_t AppendBody(char* data, size_t size, size_t count, void* user) {
  static_cast<std::string*>(user)->append(data, size * count);
  return size * count;
}

std::string Trim(std::string_view s) {
  size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string_view::npos) return "";
  size_t b = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(a, b - a + 1));
}

// keeps the Retry-After value of the last response (a new status line starts a response)
size_t ReadHeader(char* data, size_t size, size_t count, void* user) {
  auto* retry_after = static_cast<std::string*>(user);
  std::string_view line(data, size * count);
  constexpr std::string_view kName = "retry-after:";
  if (line.substr(0, 5) == "HTTP/") {
    retry_after->clear();
  } else if (line.size() >= kName.size() &&
             std::equal(kName.begin(), kName.end(), line.begin(),
                        [](char a, char b) { return a == std::tolower(static_cast<unsigned char>(b)); })) {
    *retry_after = Trim(line.substr(kName.size()));
  }
  return size * count;
}

// seconds a Retry-After value asks for (delta-seconds or an HTTP date); < 0 when unreadable
double RetryAfterSeconds(const std::string& value) {
  if (value.empty()) return -1;
  if (std::all_of(value.begin(), value.end(), [](unsigned char c) { return std::isdigit(c); })) {
    return std::strtod(value.c_str(), nullptr);
  }
  time_t when = curl_getdate(value.c_str(), nullptr);
  if (when < 0) return -1;
  return std::max(0.0, std::difftime(when, std::time(nullptr)));
}

// transport errors that retrying cannot fix
bool IsPermanent(CURLcode code) {
  switch (code) {
    case CURLE_UNSUPPORTED_PROTOCOL:
    case CURLE_URL_MALFORMAT:
    case CURLE_BAD_FUNCTION_ARGUMENT:
    case CURLE_OUT_OF_MEMORY:
    case CURLE_PEER_FAILED_VERIFICATION:
    case CURLE_SSL_CACERT_BADFILE:
    case CURLE_SSL_CERTPROBLEM:
    case CURLE_LOGIN_DENIED:
      return true;
    default:
      return false;
  }
}

const char* ReasonPhrase(long status) {
  switch (status) {
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 408: return "Request Timeout";
    case 413: return "Payload Too Large";
    case 422: return "Unprocessable Entity";
    case 429: return "Too Many Requests";
    case 500: return "Internal Server Error";
    case 502: return "Bad Gateway";
    case 503: return "Service Unavailable";
    case 504: return "Gateway Timeout";
    default: return "";
  }
}

std::string StatusText(long status) {
  std::string reason = ReasonPhrase(status);
  return "HTTP " + std::to_string(status) + (reason.empty() ? "" : " (" + reason + ")");
}

std::string Attempts(int n) { return std::to_string(n) + (n == 1 ? " attempt" : " attempts"); }

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g s", s);
  return buf;
}

}  // namespace

/// The outcome of one HTTP request.
struct ChatClient::Attempt {
  CURLcode code = CURLE_OK;
  std::string error;        // libcurl's message when code != CURLE_OK
  long status = 0;          // HTTP status when code == CURLE_OK
  std::string body;
  std::string retry_after;  // the Retry-After header, "" when absent
};

ChatClient::ChatClient(OpenAiExpanderConfig config, Logger& logger)
    : config_(std::move(config)), logger_(logger) {
  // <endpoint>/chat/completions, and the same without user:password@ for messages
  std::string base = config_.endpoint;
  while (!base.empty() && base.back() == '/') base.pop_back();
  url_ = base + "/chat/completions";
  shown_url_ = url_;
  size_t scheme = url_.find("://");
  if (scheme != std::string::npos) {
    size_t host = scheme + 3;
    size_t end = url_.find_first_of("/?#", host);
    size_t at = url_.rfind('@', end == std::string::npos ? url_.size() : end);
    if (at != std::string::npos && at >= host) {
      userinfo_ = url_.substr(host, at - host);
      shown_url_ = url_.substr(0, host) + url_.substr(at + 1);
    }
  }
}

ChatClient::~ChatClient() {
  if (curl_ != nullptr) curl_easy_cleanup(curl_);
}

std::string ChatClient::Redact(std::string text, const std::string& key) const {
  // the key and the endpoint's password never reach a message, whatever the server echoes
  std::vector<std::string> secrets;
  if (!key.empty()) secrets.push_back(key);
  // of user:password@ the password; a lone user@ may be a token
  size_t colon = userinfo_.find(':');
  std::string password = colon == std::string::npos ? userinfo_ : userinfo_.substr(colon + 1);
  if (!password.empty()) secrets.push_back(password);
  for (const std::string& secret : secrets) {
    for (size_t pos = text.find(secret); pos != std::string::npos; pos = text.find(secret, pos)) {
      text.replace(pos, secret.size(), "[redacted]");
      pos += 10;
    }
  }
  return text;
}

ChatClient::Attempt ChatClient::PostOnce(const std::string& body, const std::string& key) {
  Attempt out;
  if (curl_ == nullptr) curl_ = curl_easy_init();
  if (curl_ == nullptr) {
    out.code = CURLE_FAILED_INIT;
    out.error = "curl_easy_init failed";
    return out;
  }
  curl_easy_reset(curl_);

  // headers; "Expect:" keeps libcurl from waiting for a 100-continue on large bodies
  curl_slist* headers = nullptr;
  headers = curl_slist_append(headers, "Content-Type: application/json");
  headers = curl_slist_append(headers, "Accept: application/json");
  headers = curl_slist_append(headers, "Expect:");
  if (!key.empty()) headers = curl_slist_append(headers, ("Authorization: Bearer " + key).c_str());

  char error[CURL_ERROR_SIZE] = {0};
  curl_easy_setopt(curl_, CURLOPT_URL, url_.c_str());
  curl_easy_setopt(curl_, CURLOPT_PROTOCOLS_STR, "http,https");
  curl_easy_setopt(curl_, CURLOPT_POST, 1L);
  curl_easy_setopt(curl_, CURLOPT_POSTFIELDS, body.data());
  curl_easy_setopt(curl_, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
  curl_easy_setopt(curl_, CURLOPT_HTTPHEADER, headers);
  curl_easy_setopt(curl_, CURLOPT_USERAGENT, "demogen-expander-openai/0.1.0");
  curl_easy_setopt(curl_, CURLOPT_WRITEFUNCTION, &AppendBody);
  curl_easy_setopt(curl_, CURLOPT_WRITEDATA, &out.body);
  curl_easy_setopt(curl_, CURLOPT_HEADERFUNCTION, &ReadHeader);
  curl_easy_setopt(curl_, CURLOPT_HEADERDATA, &out.retry_after);
  curl_easy_setopt(curl_, CURLOPT_TIMEOUT_MS, static_cast<long>(std::ceil(config_.timeout_s * 1000)));
  curl_easy_setopt(curl_, CURLOPT_CONNECTTIMEOUT_MS, static_cast<long>(std::ceil(config_.connect_timeout_s * 1000)));
  curl_easy_setopt(curl_, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(curl_, CURLOPT_ERRORBUFFER, error);

  out.code = curl_easy_perform(curl_);
  if (out.code == CURLE_OK) {
    curl_easy_getinfo(curl_, CURLINFO_RESPONSE_CODE, &out.status);
  } else {
    out.error = std::string(curl_easy_strerror(out.code)) + (error[0] ? std::string(": ") + error : "");
  }
  // the handle must not keep pointers to this call's locals
  curl_easy_setopt(curl_, CURLOPT_HTTPHEADER, nullptr);
  curl_easy_setopt(curl_, CURLOPT_ERRORBUFFER, nullptr);
  curl_slist_free_all(headers);
  return out;
}

Status ChatClient::HttpError(const Attempt& a, int attempts, const std::string& key) const {
  std::string what = "POST " + shown_url_ + " answered " + StatusText(a.status);
  std::string body = Quote(Redact(a.body, key), kBodyQuoteLimit);
  if (a.status == 429 || a.status >= 500) {
    std::string hint = a.status == 429 ? "; the server limits the request rate (raise max_retries or backoff_initial_s)" : "";
    return UnavailableError(Redact(what + " after " + Attempts(attempts) + ": " + body + hint, key));
  }
  if (a.status == 401 || a.status == 403) {
    return FailedPreconditionError(Redact(what + ": " + body + "; check the key in $" + config_.api_key_env +
                                              (key.empty() ? " (it is unset or empty)" : ""),
                                          key));
  }
  if (a.status == 404) {
    return FailedPreconditionError(Redact(what + ": " + body + "; check endpoint (requests go to <endpoint>/chat/completions) and model (\"" +
                                              config_.model + "\")",
                                          key));
  }
  if (a.status >= 300 && a.status < 400) {
    return FailedPreconditionError(Redact(what + ": redirects are not followed; set endpoint to the final URL", key));
  }
  bool format_hint = config_.json_mode && (a.status == 400 || a.status == 422);
  return InvalidArgumentError(Redact(what + ": " + body + "; the server refused the request" +
                                         (format_hint ? " (a server without response_format needs json_mode = false)" : ""),
                                     key));
}

Expected<ChatReply> ChatClient::ParseCompletion(const Attempt& a, const std::string& key) const {
  std::string what = "POST " + shown_url_ + " answered " + StatusText(a.status);
  json parsed;
  try {
    parsed = json::parse(a.body);
  } catch (const json::exception&) {
    return InvalidArgumentError(Redact(what + " with a body that is not JSON; is endpoint an OpenAI-compatible API? body: " +
                                           Quote(a.body, kBodyQuoteLimit),
                                       key));
  }
  // choices[0].message.content
  const json* content = nullptr;
  const json* finish = nullptr;
  if (parsed.is_object() && parsed.contains("choices") && parsed["choices"].is_array() && !parsed["choices"].empty()) {
    const json& choice = parsed["choices"][0];
    if (choice.is_object() && choice.contains("message") && choice["message"].is_object() &&
        choice["message"].contains("content")) {
      content = &choice["message"]["content"];
    }
    if (choice.is_object() && choice.contains("finish_reason")) finish = &choice["finish_reason"];
  }
  if (content == nullptr || !content->is_string()) {
    return InvalidArgumentError(Redact(what + " without a string at choices[0].message.content (not a chat completion): " +
                                           Quote(a.body, kBodyQuoteLimit),
                                       key));
  }
  ChatReply reply;
  reply.content = content->get<std::string>();
  if (finish != nullptr && finish->is_string()) reply.finish_reason = finish->get<std::string>();
  return reply;
}

Expected<ChatReply> ChatClient::Complete(const std::vector<ChatMessage>& messages) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (CURLcode init = InitCurlOnce(); init != CURLE_OK) {
    return InternalError(std::string("curl_global_init failed: ") + curl_easy_strerror(init));
  }

  // the key, read now (never logged)
  const char* env = config_.api_key_env.empty() ? nullptr : std::getenv(config_.api_key_env.c_str());
  std::string key = Trim(env ? env : "");
  if (key.find_first_of("\r\n") != std::string::npos) {
    return FailedPreconditionError("$" + config_.api_key_env + " holds a line break; it must hold the key alone");
  }

  // the request body
  json request = {{"model", config_.model}, {"messages", json::array()}, {"temperature", config_.temperature},
                  {"max_tokens", config_.max_tokens}, {"stream", false}};
  for (const ChatMessage& m : messages) request["messages"].push_back({{"role", m.role}, {"content", m.content}});
  if (config_.seed >= 0) request["seed"] = config_.seed;
  if (config_.json_mode) request["response_format"] = {{"type", "json_object"}};
  std::string body = Dump(request);
  logger_.Debug("POST " + shown_url_ + ": model \"" + config_.model + "\", " + std::to_string(messages.size()) +
                " messages, " + std::to_string(body.size()) + " bytes");

  // send, retrying what may pass
  const int max_attempts = config_.max_retries + 1;
  const auto start = std::chrono::steady_clock::now();
  Attempt a;
  int attempt = 1;
  for (;; ++attempt) {
    a = PostOnce(body, key);
    std::string why;
    double asked = -1;
    if (a.code != CURLE_OK) {
      if (IsPermanent(a.code)) {
        return InvalidArgumentError(Redact("POST " + shown_url_ + " failed: " + a.error + "; check endpoint", key));
      }
      why = a.error;
    } else if (a.status >= 200 && a.status < 300) {
      auto reply = ParseCompletion(a, key);
      if (!reply.ok()) return reply.status();
      reply->attempts = attempt;
      double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      logger_.Debug("HTTP " + std::to_string(a.status) + " after " + Attempts(attempt) + " in " + Seconds(took) +
                    (reply->finish_reason.empty() ? "" : ", finish_reason " + reply->finish_reason));
      return reply;
    } else if (a.status == 429 || a.status >= 500) {
      why = StatusText(a.status);
      asked = RetryAfterSeconds(a.retry_after);
    } else {
      return HttpError(a, attempt, key);
    }
    if (attempt >= max_attempts) break;

    // the wait: what the server asked for (capped), else exponential backoff (capped)
    double wait = asked >= 0 ? std::min(asked, config_.retry_after_max_s)
                             : std::min(config_.backoff_initial_s * std::pow(2.0, attempt - 1), config_.backoff_max_s);
    logger_.Warn(Redact("POST " + shown_url_ + ": " + why + "; retry " + std::to_string(attempt) + " of " +
                            std::to_string(config_.max_retries) + " in " + Seconds(wait) +
                            (asked >= 0 ? " (Retry-After)" : ""),
                        key));
    std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  }

  // every attempt failed
  if (a.code != CURLE_OK) {
    std::string hint = a.code == CURLE_OPERATION_TIMEDOUT
                           ? "; the server did not answer within timeout_s = " + Seconds(config_.timeout_s) +
                                 " (connect_timeout_s = " + Seconds(config_.connect_timeout_s) + ")"
                           : "; is the server running and endpoint right?";
    return UnavailableError(Redact("POST " + shown_url_ + " failed after " + Attempts(attempt) + ": " + a.error + hint, key));
  }
  return HttpError(a, attempt, key);
}

}  // namespace demogen::expander_openai
