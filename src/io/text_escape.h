// Text that leaves the program: one escaping function per output format, for every string a
// user controls (the problem's name, file names, directories given with --out or --svg, and
// any text built from them). JSON needs none: the JSON library escapes (io/json_util.h).
//
// Every function decodes its input as UTF-8 and writes, instead of the character itself, a
// visible escape for what a reader must not receive raw:
//   - a byte that is not part of well-formed UTF-8: \xNN (the byte);
//   - a C0 control character or DEL: \xNN (its code point), e.g. ESC as \x1B, so that no
//     terminal sequence, bell or NUL passes; tab, line feed and carriage return pass in the
//     markup formats (where they are white space) and are escaped in terminal text (where a
//     line feed could forge a line of the report);
//   - a C1 control character (U+0080 to U+009F; U+009B starts a terminal sequence like ESC [)
//     and the non-characters U+FFFE, U+FFFF, which XML 1.0 cannot hold: \uNNNN.
// Each format then escapes its own metacharacters (below).
#pragma once

#include <string>
#include <string_view>

namespace tubecert::io {

/// Terminal and plain-text reports: the escapes above, tab and line feed included; nothing is
/// cut (io::printable cuts, for messages).
std::string text_escape(std::string_view text);

/// XML 1.0 character data and attribute values (the SVG figures): & < > " ' as entities, and
/// the escapes above, so that only characters XML allows remain (it allows no code point below
/// 0x20 other than tab, line feed and carriage return, not even as a character reference).
std::string xml_escape(std::string_view text);

/// HTML text and attribute values: the same as xml_escape (HTML forbids the same controls).
std::string html_escape(std::string_view text);

/// Inline Markdown (CommonMark with GitHub's extensions): & < > as entities, so that no HTML
/// (<script>) or autolink (<http://…>) forms; a backslash before \ ` * _ [ ] ~ | $, so that no
/// emphasis, code span, link or image (![x](http://…)), strikethrough, table cell break or
/// math forms; "://" as "\://" and "www." as "www\." so that no bare URL becomes a link;
/// outside a table cell, at the start of `text` a backslash before #, +, -, = or the dot or
/// parenthesis of "1." or "1)", so that no heading or list starts. A line feed becomes a space
/// (" · " in a table cell), so that text stays in its paragraph or cell.
std::string markdown_escape(std::string_view text, bool table_cell = false);

}  // namespace tubecert::io
