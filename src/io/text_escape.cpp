// The escaping of user-controlled text per output format (src/io/text_escape.h).
#include "io/text_escape.h"

#include <fmt/format.h>

#include <cctype>
#include <cstddef>

namespace tubecert::io {
namespace {

// The length of the well-formed UTF-8 sequence at text[i] and its code point; 0 when the byte
// there starts none (a stray continuation byte, an overlong form, a surrogate, beyond U+10FFFF,
// a sequence cut short).
std::size_t utf8_at(std::string_view text, std::size_t i, char32_t& cp) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  std::size_t len = 0;
  if (c < 0x80) len = 1, cp = c;
  else if (c >= 0xc2 && c <= 0xdf) len = 2, cp = c & 0x1f;
  else if (c >= 0xe0 && c <= 0xef) len = 3, cp = c & 0x0f;
  else if (c >= 0xf0 && c <= 0xf4) len = 4, cp = c & 0x07;
  else return 0;
  if (i + len > text.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    if ((byte(i + k) & 0xc0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3f);
  }
  if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10ffff)) || (cp >= 0xd800 && cp <= 0xdfff))
    return 0;
  return len;
}

// Whether a code point is written as a visible escape rather than itself (text_escape.h).
bool must_escape(char32_t cp, bool keep_white_space) {
  if (cp == '\t' || cp == '\n' || cp == '\r') return !keep_white_space;
  return cp < 0x20 || (cp >= 0x7f && cp <= 0x9f) || cp == 0xfffe || cp == 0xffff;
}

// `text` with every character passed to `put(out, cp, bytes)` (which appends it, escaped as
// the format needs) except those written as visible escapes.
template <class Put>
std::string escaped(std::string_view text, bool keep_white_space, Put put) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    char32_t cp = 0;
    const std::size_t len = utf8_at(text, i, cp);
    if (len == 0) {
      out += fmt::format("\\x{:02X}", static_cast<unsigned char>(text[i]));
      ++i;
      continue;
    }
    if (must_escape(cp, keep_white_space)) out += cp < 0x80 ? fmt::format("\\x{:02X}", static_cast<unsigned>(cp))
                                                            : fmt::format("\\u{:04X}", static_cast<unsigned>(cp));
    else put(out, cp, text.substr(i, len), i);
    i += len;
  }
  return out;
}

bool starts_with_at(std::string_view text, std::size_t i, std::string_view what) {
  return text.substr(i, what.size()) == what;
}

// Whether text[i] follows "www" (in any case): a bare "www." starts a link in GitHub's Markdown.
bool after_www(std::string_view text, std::size_t i) {
  if (i < 3) return false;
  for (std::size_t k = i - 3; k < i; ++k)
    if (std::tolower(static_cast<unsigned char>(text[k])) != 'w') return false;
  return true;
}

}  // namespace

std::string text_escape(std::string_view text) {
  return escaped(text, false, [](std::string& out, char32_t, std::string_view bytes, std::size_t) { out += bytes; });
}

std::string xml_escape(std::string_view text) {
  return escaped(text, true, [](std::string& out, char32_t cp, std::string_view bytes, std::size_t) {
    switch (cp) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += bytes;
    }
  });
}

std::string html_escape(std::string_view text) { return xml_escape(text); }

std::string markdown_escape(std::string_view text, bool table_cell) {
  // Where the text starts, once leading blanks are skipped: a block marker there would start a
  // heading or a list.
  std::size_t first = 0;
  while (first < text.size() && (text[first] == ' ' || text[first] == '\t')) ++first;
  std::size_t digits = first;
  while (digits < text.size() && std::isdigit(static_cast<unsigned char>(text[digits]))) ++digits;
  const std::size_t list_mark = digits > first ? digits : std::string_view::npos;  // "1." or "1)"
  return escaped(text, true, [&](std::string& out, char32_t cp, std::string_view bytes, std::size_t i) {
    switch (cp) {
      case '&': out += "&amp;"; return;
      case '<': out += "&lt;"; return;
      case '>': out += "&gt;"; return;
      case '\n': out += table_cell ? " · " : " "; return;
      case '\r': out += " "; return;
      case '\\': case '`': case '*': case '_': case '[': case ']': case '~': case '|': case '$':
        out += '\\';
        out += bytes;
        return;
      default: break;
    }
    const bool block_start = !table_cell && i == first && (cp == '#' || cp == '+' || cp == '-' || cp == '=');
    const bool list_number = !table_cell && i == list_mark && (cp == '.' || cp == ')');
    const bool url = (cp == ':' && starts_with_at(text, i, "://")) || (cp == '.' && after_www(text, i));
    if (block_start || list_number || url) out += '\\';
    out += bytes;
  });
}

}  // namespace tubecert::io
