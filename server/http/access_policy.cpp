#include "http/access_policy.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <boost/asio/ip/address.hpp>

namespace marionette::http {

namespace {

// ASCII only, inline: header values are ASCII, and the locale's tolower is a call per character.
constexpr char ascii_lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }
constexpr bool ascii_alnum(char c) {
  return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = ascii_lower(c);
  return out;
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(),
                                            [](char x, char y) { return ascii_lower(x) == ascii_lower(y); });
}

std::optional<boost::asio::ip::address> ip_literal(std::string_view host) {
  boost::system::error_code ec;
  const auto address = boost::asio::ip::make_address(std::string(host), ec);
  if (ec) return std::nullopt;
  return address;
}

bool is_loopback_host(std::string_view host) {
  if (is_loopback_name(host)) return true;
  const auto address = ip_literal(host);
  return address && address->is_loopback();
}

// "scheme://authority" of an Origin header split apart; nullopt when it has another shape.
struct origin_parts {
  std::string scheme, authority;
};
std::optional<origin_parts> split_origin(std::string_view origin) {
  const size_t sep = origin.find("://");
  if (sep == std::string_view::npos || sep == 0) return std::nullopt;
  origin_parts p{lower(origin.substr(0, sep)), lower(origin.substr(sep + 3))};
  if (p.authority.empty() || p.authority.find_first_of("/?#@ ") != std::string::npos) return std::nullopt;
  return p;
}

}  // namespace

bool is_loopback_name(std::string_view host) {
  if (!host.empty() && host.back() == '.') host.remove_suffix(1);
  constexpr std::string_view name = "localhost";
  if (host.size() < name.size() || !iequals(host.substr(host.size() - name.size()), name)) return false;
  return host.size() == name.size() || host[host.size() - name.size() - 1] == '.';
}

std::optional<std::string> authority_host(std::string_view authority) {
  std::string_view host = authority;
  if (!host.empty() && host.front() == '[') {
    const size_t close = host.find(']');
    if (close == std::string_view::npos) return std::nullopt;
    const std::string_view rest = host.substr(close + 1);
    if (!rest.empty() && rest.front() != ':') return std::nullopt;
    host = host.substr(1, close - 1);
    if (!ip_literal(host)) return std::nullopt;  // only an IPv6 address goes in brackets
  } else if (const size_t colon = host.rfind(':'); colon != std::string_view::npos) {
    const std::string_view port = host.substr(colon + 1);
    if (!std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return std::nullopt;
    host = host.substr(0, colon);
  }
  if (host.empty()) return std::nullopt;
  for (char c : host)
    if (!(ascii_alnum(c) || c == '-' || c == '.' || c == '_' || c == ':')) return std::nullopt;
  std::string out = lower(host);
  if (out.size() > 1 && out.back() == '.') out.pop_back();
  return out;
}

std::optional<std::string> refuse_host(std::string_view host, const access_rules& rules) {
  if (host.empty()) return std::nullopt;  // HTTP/1.0 without Host: no browser sends that
  const auto name = authority_host(host);
  if (!name) return "malformed Host header";
  if (is_loopback_name(*name) || ip_literal(*name)) return std::nullopt;
  for (const auto& allowed : rules.allowed_hosts)
    if (iequals(allowed, *name)) return std::nullopt;
  return fmt::format(
      "host \"{}\" is not this daemon's: use its IP address or localhost, or add the "
      "name to server.allowed_hosts",
      *name);
}

std::optional<std::string> refuse_origin(bool present, std::string_view origin, std::string_view host,
                                         const access_rules& rules) {
  if (!present) return std::nullopt;
  const auto refused = [&] {
    return fmt::format("origin \"{}\" may not call this daemon: add it to server.allowed_origins",
                       origin.substr(0, 200));
  };
  const auto parts = split_origin(origin);
  if (!parts) return refused();
  const auto origin_host = authority_host(parts->authority);
  if (!origin_host) return refused();
  if (!host.empty() && iequals(parts->authority, host)) return std::nullopt;  // same origin
  if (is_loopback_host(*origin_host)) return std::nullopt;
  const std::string normalised = fmt::format("{}://{}", parts->scheme, parts->authority);
  for (const auto& allowed : rules.allowed_origins) {
    std::string_view a = allowed;
    while (!a.empty() && a.back() == '/') a.remove_suffix(1);
    if (iequals(a, normalised)) return std::nullopt;
  }
  return refused();
}

bool media_type_is(std::string_view content_type, std::string_view wanted) {
  std::string_view type = content_type.substr(0, content_type.find(';'));
  while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.remove_suffix(1);
  while (!type.empty() && (type.front() == ' ' || type.front() == '\t')) type.remove_prefix(1);
  return iequals(type, wanted);
}

bool token_matches(std::string_view given, std::string_view token) {
  // The loop runs over the token, never the input, so its time says nothing about the token; the
  // input's length enters only the result.
  unsigned diff = given.size() == token.size() ? 0u : 1u;
  for (size_t i = 0; i < token.size(); ++i) {
    const unsigned char g = given.empty() ? 0 : static_cast<unsigned char>(given[i % given.size()]);
    diff |= g ^ static_cast<unsigned char>(token[i]);
  }
  return diff == 0 && !token.empty();
}

bool bearer_matches(std::string_view authorization, std::string_view token) {
  constexpr std::string_view scheme = "bearer";
  if (authorization.size() <= scheme.size() || !iequals(authorization.substr(0, scheme.size()), scheme))
    return false;
  std::string_view credentials = authorization.substr(scheme.size());
  if (credentials.front() != ' ' && credentials.front() != '\t') return false;
  while (!credentials.empty() && (credentials.front() == ' ' || credentials.front() == '\t'))
    credentials.remove_prefix(1);
  while (!credentials.empty() && (credentials.back() == ' ' || credentials.back() == '\t'))
    credentials.remove_suffix(1);
  return token_matches(credentials, token);
}

}  // namespace marionette::http
