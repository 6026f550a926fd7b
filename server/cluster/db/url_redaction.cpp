#include "server/cluster/db/url_redaction.h"

#include <libpq-fe.h>

#include <algorithm>
#include <cctype>
#include <utility>

namespace specula::cluster {
namespace {

using Span = std::pair<size_t, size_t>;  // [begin, end) of a password in the address

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// %XX sequences decoded; a malformed one is kept as written.
std::string percentDecode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && hexValue(s[i + 1]) >= 0 && hexValue(s[i + 2]) >= 0) {
      out += static_cast<char>(hexValue(s[i + 1]) * 16 + hexValue(s[i + 2]));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// The password of user:password in [begin, at), if there is a colon.
void userInfoPassword(const std::string& url, size_t begin, size_t at, std::vector<Span>& spans) {
  const size_t colon = url.find(':', begin);
  if (colon != std::string::npos && colon < at) spans.emplace_back(colon + 1, at);
}

size_t afterScheme(const std::string& url) {
  for (const char* scheme : {"postgresql://", "postgres://"})
    if (startsWith(url, scheme)) return std::char_traits<char>::length(scheme);
  return 0;
}

// libpq's own rule: the credentials end at the first '@' that comes before any '/'.
size_t libpqCredentialsEnd(const std::string& url, size_t begin) {
  size_t p = begin;
  while (p < url.size() && url[p] != '@' && url[p] != '/') ++p;
  return p < url.size() && url[p] == '@' ? p : std::string::npos;
}

// The last '@' before the query: where the credentials end for a password with a raw '/'.
size_t lastAtBeforeQuery(const std::string& url, size_t begin) {
  const size_t query = url.find('?', begin);
  const size_t at = url.rfind('@', query);
  return at != std::string::npos && at >= begin ? at : std::string::npos;
}

// postgresql://[user[:password]@]host...[?key=value&...]
std::vector<Span> uriPasswordSpans(const std::string& url, size_t begin) {
  std::vector<Span> spans;
  size_t at = libpqCredentialsEnd(url, begin);
  if (at == std::string::npos) at = lastAtBeforeQuery(url, begin);  // see misreadPasswordProblem
  size_t hostStart = begin;
  if (at != std::string::npos) {
    userInfoPassword(url, begin, at, spans);
    hostStart = at + 1;
  }
  const size_t query = url.find('?', hostStart);
  if (query == std::string::npos) return spans;
  for (size_t k = query + 1; k <= url.size();) {
    size_t end = url.find('&', k);
    if (end == std::string::npos) end = url.size();
    const size_t eq = url.find('=', k);
    if (eq != std::string::npos && eq < end && percentDecode(url.substr(k, eq - k)) == "password")
      spans.emplace_back(eq + 1, end);
    k = end + 1;
  }
  return spans;
}

// key=value key='quoted \' value' ...
std::vector<Span> keywordPasswordSpans(const std::string& s) {
  std::vector<Span> spans;
  size_t i = 0;
  const auto skipSpace = [&] {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  };
  while (true) {
    skipSpace();
    if (i >= s.size()) break;
    const size_t keyStart = i;
    while (i < s.size() && s[i] != '=' && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    const std::string key = s.substr(keyStart, i - keyStart);
    skipSpace();
    if (i >= s.size() || s[i] != '=') break;  // not key=value: nothing more to find
    ++i;
    skipSpace();
    size_t begin = i, end = i;
    if (i < s.size() && s[i] == '\'') {
      begin = ++i;
      while (i < s.size() && s[i] != '\'') i += (s[i] == '\\' && i + 1 < s.size()) ? 2 : 1;
      end = std::min(i, s.size());
      if (i < s.size()) ++i;
    } else {
      while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
      end = i;
    }
    if (key == "password") spans.emplace_back(begin, end);
  }
  return spans;
}

std::vector<Span> passwordSpans(const std::string& url) {
  const size_t begin = afterScheme(url);
  return begin ? uriPasswordSpans(url, begin) : keywordPasswordSpans(url);
}

void addSecret(std::vector<std::string>& secrets, std::string s) {
  if (!s.empty() && std::find(secrets.begin(), secrets.end(), s) == secrets.end()) secrets.push_back(std::move(s));
}

}  // namespace

std::string redactUrl(const std::string& url) {
  std::vector<Span> spans = passwordSpans(url);
  std::sort(spans.begin(), spans.end());
  std::string out;
  size_t done = 0;
  for (const auto& [begin, end] : spans) {
    if (begin < done) continue;  // overlapping spans (cannot happen with one rule per form)
    out.append(url, done, begin - done);
    out += kRedacted;
    done = end;
  }
  out.append(url, done, std::string::npos);
  return out;
}

std::vector<std::string> urlSecrets(const std::string& url) {
  std::vector<std::string> secrets;
  for (const auto& [begin, end] : passwordSpans(url)) {
    const std::string raw = url.substr(begin, end - begin);
    addSecret(secrets, raw);
    addSecret(secrets, percentDecode(raw));
  }
  // And the password as libpq itself reads the address, whatever form it has.
  char* error = nullptr;
  if (PQconninfoOption* options = PQconninfoParse(url.c_str(), &error)) {
    for (PQconninfoOption* o = options; o->keyword; ++o)
      if (std::string(o->keyword) == "password" && o->val) addSecret(secrets, o->val);
    PQconninfoFree(options);
  }
  PQfreemem(error);
  // Longest first, so that scrubbing a secret never leaves the tail of a longer one.
  std::sort(secrets.begin(), secrets.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return secrets;
}

std::string misreadPasswordProblem(const std::string& url) {
  const size_t begin = afterScheme(url);
  if (!begin || libpqCredentialsEnd(url, begin) != std::string::npos ||
      lastAtBeforeQuery(url, begin) == std::string::npos)
    return "";
  return "the address has an '@' after a '/', which libpq does not read as user:password@host: write a '/' in "
         "the password as %2F (and an '@' in the database name as %40)";
}

std::string scrubSecrets(std::string text, const std::vector<std::string>& secrets) {
  for (const std::string& secret : secrets) {
    if (secret.empty()) continue;
    const size_t step = std::char_traits<char>::length(kRedacted);
    for (size_t at = text.find(secret); at != std::string::npos; at = text.find(secret, at + step))
      text.replace(at, secret.size(), kRedacted);
  }
  return text;
}

}  // namespace specula::cluster
