// The second hardening probe (issue 24), items 10 and 11: what leaves the program.
//
// Item 10: `merge` refuses a part whose records contradict themselves (a feasible run with a
// failure, more steps than the simulation has, a failure after the last step taken, QP counts
// that do not follow from the steps, ...), naming the part, the column and the point; the
// parts are real shards of the reference example, each mutated in one place.
//
// Item 11: control characters, Markdown and HTML in the problem's name and in the file name
// reach no output raw: terminal text shows them as \x1B escapes, the SVG figures stay
// well-formed XML, report.md shows a Markdown image literally and report.html holds no
// <script>. The problem is tests/data/probe2/outputs_hostile_name.yaml; the test copies it to
// a file whose name holds ESC and BEL.
#include <boost/test/unit_test.hpp>

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.h"
#include "io/text_escape.h"

namespace fs = std::filesystem;
using nlohmann::json;
using tubecert_test::read_file;
using tubecert_test::run_shell;

namespace {

const std::string kSource = TUBECERT_SOURCE_DIR;
const std::string kRef = kSource + "/examples/reference.yaml";
const std::string kHostile = kSource + "/tests/data/probe2/outputs_hostile_name.yaml";
// The name that file holds, as the YAML parser decodes it.
const std::string kHostileName =
    "\x1b[31mred\x07 ![x](http://evil/a.png) <script>alert(1)</script> *bold* www.evil.example";

fs::path temp_dir(const std::string& name) { return tubecert_test::fresh_temp_dir("test_probe2_outputs", name); }

// A path as one shell word (the paths here hold no single quote).
std::string sh(const fs::path& path) { return "'" + path.string() + "'"; }

struct Run {
  int status = -1;
  std::string out, err;
};

// `tubecert <args>` with stdout and stderr kept apart (stderr through a file in `dir`).
Run run(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const tubecert_test::CliRun r = run_shell(std::string(TUBECERT_CLI) + " " + args + " 2>" + sh(err));
  return {r.status, r.out, read_file(err.string())};
}

// The bytes of `s` below 0x20 other than line feed and tab, with their offsets ("" when none).
std::string control_bytes(const std::string& s) {
  std::string found;
  for (std::size_t i = 0; i < s.size() && found.size() < 200; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 && c != '\n' && c != '\t') {
      char b[32];
      std::snprintf(b, sizeof b, "0x%02X at %zu; ", c, i);
      found += b;
    }
  }
  return found;
}

// ---- item 10 --------------------------------------------------------------------------------

// Two real shards of the reference example at grid step 2 (18 points, 9 in each).
struct Shards {
  fs::path dir;
  std::string file[2];
  json part[2];
};

const Shards& shards() {
  static const Shards s = [] {
    Shards r;
    r.dir = temp_dir("merge");
    for (int i = 0; i < 2; ++i) {
      const tubecert_test::CliRun c = tubecert_test::run_cli("--out " + sh(r.dir) + " sweep " + kRef +
                                                             " --grid-step 2 --shard " + std::to_string(i + 1) + "/2");
      BOOST_REQUIRE(c.status == 0);
      r.file[i] = (r.dir / ("sweep-shard-" + std::to_string(i + 1) + "-of-2.json")).string();
      r.part[i] = json::parse(read_file(r.file[i]));
    }
    return r;
  }();
  return s;
}

// The index of a controller's column block in a part.
std::size_t controller(const json& part, const std::string& name) {
  for (std::size_t c = 0; c < part["controllers"].size(); ++c)
    if (part["controllers"][c]["name"] == name) return c;
  BOOST_FAIL("no controller " + name);
  return 0;
}

// The first point of a controller's columns for which `pick` holds.
std::size_t point(const json& cs, const std::function<bool(const json&, std::size_t)>& pick) {
  for (std::size_t p = 0; p < cs["steps"].size(); ++p)
    if (pick(cs, p)) return p;
  BOOST_FAIL("no such point in the shard");
  return 0;
}

struct Mutation {
  const char* what;
  int shard;                // 0 or 1: the part that is mutated
  const char* controller;   // whose columns
  std::function<bool(const json&, std::size_t)> pick;  // which point
  std::function<void(json& cs, std::size_t p)> change;
  const char* column;       // the column the refusal names
};

bool qp_failure(const json& cs, std::size_t p) { return cs["failure"][p] == "QP"; }
bool feasible(const json& cs, std::size_t p) { return cs["feasible"][p] == true; }
bool input_failure(const json& cs, std::size_t p) { return cs["failure"][p] == "u(k) ∈ U"; }
bool any_point(const json&, std::size_t) { return true; }

}  // namespace

BOOST_AUTO_TEST_CASE(the_unchanged_shards_merge) {
  const Shards& s = shards();
  const Run r = run("merge " + kRef + " " + sh(s.file[0]) + " " + sh(s.file[1]), s.dir);
  BOOST_TEST(r.status == 0, r.err);
  BOOST_TEST(r.out.find("validation (docs/method.md §5)") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(merge_refuses_records_that_contradict_themselves) {
  const Shards& s = shards();
  const std::vector<Mutation> cases{
      // The probe of the issue: a QP failure at step 0 recorded as a feasible run of one step.
      {"feasible with a QP failure", 0, "RMPC-L1", qp_failure,
       [](json& cs, std::size_t p) { cs["feasible"][p] = true, cs["steps"][p] = 1; }, "feasible"},
      {"more steps than N", 0, "RMPC-L1", feasible, [](json& cs, std::size_t p) { cs["steps"][p] = 1000000; }, "steps"},
      {"a feasible run that stopped early", 0, "RMPC-L1", feasible,
       [](json& cs, std::size_t p) { cs["steps"][p] = 10, cs["qp_count"][p] = 10; }, "failure"},
      {"a QP failure before the last step", 1, "RMPC", qp_failure,
       [](json& cs, std::size_t p) { cs["steps"][p] = cs["steps"][p].get<int>() + 3; }, "failure_step"},
      {"an input failure after the last step", 0, "LQR", input_failure,
       [](json& cs, std::size_t p) { cs["failure_step"][p] = 7; }, "failure_step"},
      {"no failure but a failure step", 0, "MPC", feasible, [](json& cs, std::size_t p) { cs["failure_step"][p] = 0; },
       "failure_step"},
      {"a failure name no run writes", 0, "LQR", input_failure,
       [](json& cs, std::size_t p) { cs["failure"][p] = "teleported"; }, "failure"},
      {"a QP failure of a controller without QPs", 0, "LQR", input_failure,
       [](json& cs, std::size_t p) { cs["failure"][p] = "QP", cs["failure_step"][p] = cs["steps"][p]; }, "failure"},
      {"the run's end only in one notion", 0, "RMPC-L1", qp_failure,
       [](json& cs, std::size_t p) {
         cs["failure_outer"][p] = "", cs["failure_outer_step"][p] = -1, cs["feasible_outer"][p] = true;
       },
       "failure_outer"},
      {"a verified infeasibility without a QP failure", 0, "MPC", feasible,
       [](json& cs, std::size_t p) { cs["verified"][p] = true; }, "verified"},
      {"a cost of a run that did not complete", 0, "RMPC", qp_failure,
       [](json& cs, std::size_t p) { cs["cost"][p] = 12.5; }, "cost"},
      {"a failed certificate of a controller without certificates", 0, "MPC", feasible,
       [](json& cs, std::size_t p) { cs["certificates_hold"][p] = false, cs["failed_certificate"][p] = "u(k) ∈ U"; },
       "certificates_hold"},
      {"more references outside U than steps", 1, "LQR-L1", any_point,
       [](json& cs, std::size_t p) { cs["reference_outside_U"][p] = cs["steps"][p].get<int>() + 1; },
       "reference_outside_U"},
  };
  for (const Mutation& m : cases) {
    json part = s.part[m.shard];
    const std::size_t c = controller(part, m.controller);
    json& cs = part["controllers"][c];
    const std::size_t p = point(cs, m.pick);
    const int qp_before = cs["qp_count"][p].get<int>();
    m.change(cs, p);
    // The total stays the sum of the points' counts, so that the record is what is refused.
    part["qp_count"] = part["qp_count"].get<int>() + cs["qp_count"][p].get<int>() - qp_before;
    const fs::path file = s.dir / ("mutated-" + std::to_string(m.shard + 1) + ".json");
    std::ofstream(file) << part.dump();
    const std::string other = sh(s.file[1 - m.shard]);
    const Run r = run("merge " + kRef + " " + (m.shard == 0 ? sh(file) + " " + other : other + " " + sh(file)), s.dir);
    BOOST_TEST(r.status == 2, m.what << ": " << r.err);
    BOOST_TEST(r.out.size() == 0u, m.what);  // nothing reported from it
    const std::string key = "controllers[" + std::to_string(c) + "]." + m.column + "[" + std::to_string(p) + "]";
    BOOST_TEST(r.err.find(file.string() + ": " + key + ": expected ") != std::string::npos, m.what << ": " << r.err);
    // The grid point, counted in the whole grid (entry p of shard i is point 2p + i - 1).
    const std::string grid_point = std::string(m.controller) + " at grid point " + std::to_string(2 * p + m.shard);
    BOOST_TEST(r.err.find(grid_point) != std::string::npos, m.what << ": " << r.err);
  }
}

BOOST_AUTO_TEST_CASE(a_refused_merge_writes_nothing) {
  const Shards& s = shards();
  json part = s.part[0];
  json& cs = part["controllers"][controller(part, "RMPC-L1")];
  cs["feasible"][point(cs, qp_failure)] = true;
  const fs::path file = s.dir / "mutated-out.json", out = s.dir / "out";
  std::ofstream(file) << part.dump();
  const Run r = run("--out " + sh(out) + " merge " + kRef + " " + sh(file) + " " + sh(s.file[1]), s.dir);
  BOOST_TEST(r.status == 2, r.err);
  BOOST_TEST(!fs::exists(out));
}

// ---- item 11 --------------------------------------------------------------------------------

namespace {

// Why `s` is not well-formed XML 1.0 as far as the figures' markup goes (elements, quoted
// attributes, character data, the five predefined entities and numeric references); "" when it is.
std::string xml_fault(const std::string& s) {
  // Characters: UTF-8, and only those XML 1.0 allows.
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (len == 0 || i + len > s.size()) return "a byte that starts no UTF-8 character at " + std::to_string(i);
    std::uint32_t cp = len == 1 ? c : c & (0x7f >> len);
    for (std::size_t k = 1; k < len; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xc0) != 0x80) return "a broken UTF-8 character at " + std::to_string(i);
      cp = (cp << 6) | (d & 0x3f);
    }
    const bool allowed = cp == 0x9 || cp == 0xa || cp == 0xd || (cp >= 0x20 && cp <= 0xd7ff) ||
                         (cp >= 0xe000 && cp <= 0xfffd) || (cp >= 0x10000 && cp <= 0x10ffff);
    if (!allowed) return "the code point " + std::to_string(cp) + ", which XML 1.0 cannot hold, at " + std::to_string(i);
    i += len;
  }
  // References: every & starts one.
  for (std::size_t i = s.find('&'); i != std::string::npos; i = s.find('&', i + 1)) {
    const std::size_t e = s.find(';', i);
    const std::string name = e == std::string::npos ? "" : s.substr(i + 1, e - i - 1);
    bool ok = name == "amp" || name == "lt" || name == "gt" || name == "quot" || name == "apos";
    if (!ok && name.size() > 1 && name[0] == '#') {
      const bool hex = name[1] == 'x';
      ok = name.size() > (hex ? 2u : 1u) &&
           name.find_first_not_of(hex ? "0123456789abcdefABCDEF" : "0123456789", hex ? 2 : 1) == std::string::npos;
    }
    if (!ok) return "an '&' that starts no reference at " + std::to_string(i);
  }
  // Elements: tags nest, attributes are quoted, no '<' outside markup.
  std::vector<std::string> open;
  bool root_seen = false;
  for (std::size_t i = s.find('<'); i != std::string::npos; i = s.find('<', i)) {
    const auto name_char = [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' || c == '.';
    };
    std::size_t j = i + 1;
    const bool closing = j < s.size() && s[j] == '/';
    if (closing) ++j;
    const std::size_t name_start = j;
    while (j < s.size() && name_char(s[j])) ++j;
    const std::string name = s.substr(name_start, j - name_start);
    if (name.empty()) return "a '<' that starts no tag at " + std::to_string(i);
    bool self_closing = false;
    for (;;) {
      while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j]))) ++j;
      if (j >= s.size()) return "an unterminated tag at " + std::to_string(i);
      if (s[j] == '>') break;
      if (s.compare(j, 2, "/>") == 0 && !closing) {
        self_closing = true;
        ++j;
        break;
      }
      if (closing) return "an attribute in a closing tag at " + std::to_string(i);
      const std::size_t a = j;
      while (j < s.size() && name_char(s[j])) ++j;
      if (j == a || j + 1 >= s.size() || s[j] != '=' || (s[j + 1] != '"' && s[j + 1] != '\''))
        return "an attribute that is not name=\"value\" at " + std::to_string(a);
      const std::size_t end = s.find(s[j + 1], j + 2);
      if (end == std::string::npos) return "an unterminated attribute value at " + std::to_string(a);
      if (s.find('<', j + 2) < end) return "a '<' in an attribute value at " + std::to_string(a);
      j = end + 1;
    }
    if (closing) {
      if (open.empty() || open.back() != name) return "</" + name + "> closes no open <" + name + ">";
      open.pop_back();
    } else {
      if (open.empty() && root_seen) return "a second root element <" + name + ">";
      root_seen = true;
      if (!self_closing) open.push_back(name);
    }
    i = j + 1;
  }
  if (!open.empty()) return "<" + open.back() + "> is never closed";
  if (!root_seen) return "no element";
  return "";
}

// The hostile problem under a file name that holds ESC and BEL, in its own directory.
fs::path hostile_file(const fs::path& dir) {
  const fs::path f = dir / "ctl\x1b[32m\x07name.yaml";
  fs::copy_file(kHostile, f, fs::copy_options::overwrite_existing);
  return f;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_escape_functions) {
  using namespace tubecert::io;
  // Terminal text: every control character (line feed and tab too), C1 controls, stray bytes.
  BOOST_TEST(text_escape("\x1b[31mred\x07") == "\\x1B[31mred\\x07");
  BOOST_TEST(text_escape("a\nb\tc\x7f") == "a\\x0Ab\\x09c\\x7F");
  BOOST_TEST(text_escape("\xc2\x9b" "1m") == "\\u009B1m");  // U+009B, the one-character CSI
  BOOST_TEST(text_escape("\xff θ") == "\\xFF θ");
  BOOST_TEST(text_escape("<b> & *x*") == "<b> & *x*");  // no markup in plain text
  // XML: entities and only characters XML 1.0 holds; white space stays.
  BOOST_TEST(xml_escape("a<b>&\"'") == "a&lt;b&gt;&amp;&quot;&#39;");
  BOOST_TEST(xml_escape("\x1b[0m\x01\n\t") == "\\x1B[0m\\x01\n\t");
  BOOST_TEST(xml_escape("\xef\xbf\xbe") == "\\uFFFE");
  BOOST_TEST(xml_escape("\xed\xa0\x80") == "\\xED\\xA0\\x80");  // a surrogate is not UTF-8
  BOOST_TEST(html_escape("<script>alert('x')</script>\x07") == "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;\\x07");
  // Markdown: no image, link, HTML, emphasis, code, bare URL, heading or list forms.
  BOOST_TEST(markdown_escape("![x](http://evil/a.png)") == "!\\[x\\](http\\://evil/a.png)");
  BOOST_TEST(markdown_escape("<script> & *b* _i_ `c` ~s~ $m$") ==
             "&lt;script&gt; &amp; \\*b\\* \\_i\\_ \\`c\\` \\~s\\~ \\$m\\$");
  BOOST_TEST(markdown_escape("see www.evil.example") == "see www\\.evil.example");
  BOOST_TEST(markdown_escape("# title") == "\\# title");
  BOOST_TEST(markdown_escape("12. item") == "12\\. item");
  BOOST_TEST(markdown_escape("a\\b") == "a\\\\b");
  BOOST_TEST(markdown_escape("a|b\nc", true) == "a\\|b · c");
  BOOST_TEST(markdown_escape("-1.5", true) == "-1.5");  // a table cell starts no list
  BOOST_TEST(markdown_escape("K_H\x1b") == "K\\_H\\x1B");
}

BOOST_AUTO_TEST_CASE(the_text_reports_show_control_characters_escaped) {
  const fs::path dir = temp_dir("text");
  const fs::path f = hostile_file(dir);
  const std::vector<std::string> commands{
      "bounds",
      "sets --svg " + sh(dir / "sets\x1b[1m"),
      "simulate --svg " + sh(dir / "sim\x07"),
      "simulate-l1",
      "proofs-check",
      "sweep --grid-step 1",
      "certify --grid-step 1",
  };
  for (const std::string& c : commands) {
    const Run r = run(c + " " + sh(f), dir);
    BOOST_TEST(r.status == 0, c << ": " << r.err);
    BOOST_TEST(control_bytes(r.out) == "", c);
    BOOST_TEST(control_bytes(r.err) == "", c);
  }
  // The name and the file are shown, escaped, where the reports name them.
  const Run b = run("bounds " + sh(f), dir);
  BOOST_TEST(b.out.find("\\x1B[31mred\\x07 ![x](http://evil/a.png) <script>") != std::string::npos, b.out);
  BOOST_TEST(b.out.find("ctl\\x1B[32m\\x07name.yaml") != std::string::npos, b.out);
  const Run s = run("sets --svg " + sh(dir / "sets\x1b[1m") + " " + sh(f), dir);
  BOOST_TEST(s.out.find("wrote " + (dir / "sets\\x1B[1m").string()) != std::string::npos, s.out);
  // The figures of `sets --svg` and `simulate --svg` carry the name and stay XML.
  for (const fs::path& d : {dir / "sets\x1b[1m", dir / "sim\x07"})
    for (const auto& e : fs::directory_iterator(d)) {
      const std::string svg = read_file(e.path().string());
      const std::string fault = xml_fault(svg);
      BOOST_TEST(fault == "", e.path().filename().string() << ": " << fault);
      BOOST_TEST(svg.find("\\x1B[31mred\\x07") != std::string::npos, e.path().filename().string());
    }
  // A message about the file (a missing one) is escaped too.
  const Run missing = run("bounds " + sh(dir / "no\x1b[2Jsuch.yaml"), dir);
  BOOST_TEST(missing.status == 2);
  BOOST_TEST(control_bytes(missing.err) == "", missing.err);
}

BOOST_AUTO_TEST_CASE(the_report_pages_and_figures_show_the_name_literally) {
  const fs::path dir = temp_dir("reproduce");
  const fs::path f = hostile_file(dir), out = dir / "out";
  const Run r = run("--out " + sh(out) + " reproduce " + sh(f) + " --grid-step 0.5 --no-adversarial", dir);
  BOOST_TEST(r.status == 0, r.err);
  BOOST_TEST(control_bytes(r.out) == "");
  BOOST_TEST(control_bytes(r.err) == "");
  // Every figure is well-formed XML and shows the name with its controls escaped.
  int figures = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().extension() != ".svg") continue;
    ++figures;
    const std::string svg = read_file(e.path().string());
    const std::string fault = xml_fault(svg);
    BOOST_TEST(fault == "", e.path().filename().string() << ": " << fault);
    BOOST_TEST(svg.find("\\x1B[31mred\\x07 ![x](http://evil/a.png) &lt;script&gt;") != std::string::npos,
               e.path().filename().string());
  }
  BOOST_TEST(figures >= 5);
  // report.md: the image and the script as text, the emphasis and the URL not formed.
  const std::string md = read_file((out / "report.md").string());
  BOOST_TEST(control_bytes(md) == "");
  BOOST_TEST(md.find("# tubecert reproduce: \\x1B\\[31mred\\x07 !\\[x\\](http\\://evil/a.png) "
                     "&lt;script&gt;alert(1)&lt;/script&gt; \\*bold\\* www\\.evil.example\n") != std::string::npos);
  BOOST_TEST(md.find("![x](") == std::string::npos);
  BOOST_TEST(md.find("<script") == std::string::npos);
  BOOST_TEST(md.find("ctl\\x1B\\[32m\\x07name.yaml. tubecert ") != std::string::npos);  // "Problem file: …"
  // The page's own figures are still linked.
  BOOST_TEST(md.find("](eval_final_error.svg)") != std::string::npos);
  // report.html: no script element, no control character, the name as text.
  const std::string html = read_file((out / "report.html").string());
  BOOST_TEST(control_bytes(html) == "");
  BOOST_TEST(html.find("<script") == std::string::npos);
  BOOST_TEST(html.find("<title>tubecert reproduce: \\x1B[31mred\\x07 ![x](http://evil/a.png) "
                       "&lt;script&gt;alert(1)&lt;/script&gt;") != std::string::npos);
  // report.json keeps the name exactly (the JSON library escapes it).
  const json j = json::parse(read_file((out / "report.json").string()));
  BOOST_TEST(j["problem"].get<std::string>() == kHostileName);
}
