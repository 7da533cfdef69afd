// Who may call the daemon (docs/api.md, "Security"). The local user is trusted; web pages and the
// network are not. Any page the user opens can make the browser send requests to 127.0.0.1, so:
//   - the Host check refuses a name that is not the daemon's (DNS rebinding: a page's own name
//     made to resolve to 127.0.0.1 would otherwise be same-origin with the daemon);
//   - the Origin check refuses WebSocket upgrades and mutating requests sent by a foreign page;
//   - the token, when one is configured, is compared without leaking its length or content;
//   - a body must be of its route's media type.
// Pure functions of header values and the settings; thread-safe.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace marionette::http {

struct access_rules {
  std::vector<std::string> allowed_hosts;    // names (no port) accepted besides IPs and loopback names
  std::vector<std::string> allowed_origins;  // "scheme://host[:port]" accepted besides loopback ones
};

// A loopback host name: "localhost" or a name under ".localhost" (RFC 6761), any case, with or
// without a final dot.
bool is_loopback_name(std::string_view host);

// The host part of a Host header or an origin's authority ("name", "1.2.3.4", "[::1]", each with
// an optional ":port"), lower-cased, brackets and a final dot removed; nullopt when malformed.
std::optional<std::string> authority_host(std::string_view authority);

// Why the Host header `host` is refused, or nullopt when it is accepted: absent, an IP literal, a
// loopback name, or one of rules.allowed_hosts.
std::optional<std::string> refuse_host(std::string_view host, const access_rules& rules);

// Why the request's Origin is refused, or nullopt when it is accepted: no Origin header
// (`present` false: games, scripts, curl), an origin whose host is a loopback name or address,
// the origin the request was sent to (its authority equals `host`, the request's accepted Host),
// or one of rules.allowed_origins. "null" (sandboxed frames, file: pages) is refused.
std::optional<std::string> refuse_origin(bool present, std::string_view origin, std::string_view host,
                                         const access_rules& rules);

// The media type of a Content-Type value is `wanted`: parameters (charset) and blanks aside, in
// any case. A JSON route takes only application/json, so the bodies a page may send without a
// preflight (text/plain, forms) never reach it.
bool media_type_is(std::string_view content_type, std::string_view wanted);

// `given` equals `token`, in time that depends on the token's length only.
bool token_matches(std::string_view given, std::string_view token);

// An Authorization header value "Bearer <token>" (scheme in any case, RFC 7235) carrying `token`.
bool bearer_matches(std::string_view authorization, std::string_view token);

}  // namespace marionette::http
