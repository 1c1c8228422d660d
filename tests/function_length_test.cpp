// No function in core/ is longer than kMaxFunctionLines lines, counted from the line of its
// body's opening brace to the line of its closing brace (both included). A longer function is
// split into named steps, each with its contract, so a reader sees one step at a time.
//
// The scan is a source scan, not a parse: comments, string and character literals and
// preprocessor lines are blanked, then braces are matched. A brace at namespace or class scope
// whose declaration has a parameter list (a '(' before any namespace/class/struct/union/enum
// keyword) opens a function; every brace inside it (blocks, lambdas, initialisers) belongs to
// it. Lambdas and initialisers at namespace scope count as functions only when their
// declaration has a parameter list.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/test_support.hpp"

namespace {

constexpr int kMaxFunctionLines = 150;

struct FunctionSpan {
  std::string name;
  int open_line = 0;   // 1-based line of the body's '{'
  int close_line = 0;  // 1-based line of the matching '}'
  int lines() const { return close_line - open_line + 1; }
};

bool IsIdentChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
}

// `src` with comments, string/character literals and preprocessor lines replaced by spaces
// (newlines kept, so line numbers stay).
std::string Blanked(const std::string& src) {
  std::string out = src;
  const size_t n = src.size();
  auto blank = [&](size_t from, size_t to) {
    for (size_t k = from; k < to && k < n; ++k)
      if (out[k] != '\n') out[k] = ' ';
  };
  bool line_start = true;  // only blanks since the last newline
  size_t i = 0;
  while (i < n) {
    const char c = src[i];
    if (c == '\n') {
      line_start = true;
      ++i;
      continue;
    }
    if (line_start && c == '#') {  // preprocessor line, with its continuations
      size_t j = i;
      for (;;) {
        size_t k = src.find('\n', j);
        if (k == std::string::npos) k = n;
        if (k > 0 && src[k - 1] == '\\' && k < n) {
          j = k + 1;
          continue;
        }
        blank(i, k);
        i = k;
        break;
      }
      continue;
    }
    if (c != ' ' && c != '\t') line_start = false;
    if (src.compare(i, 2, "//") == 0) {
      size_t k = src.find('\n', i);
      if (k == std::string::npos) k = n;
      blank(i, k);
      i = k;
      continue;
    }
    if (src.compare(i, 2, "/*") == 0) {
      size_t k = src.find("*/", i + 2);
      k = k == std::string::npos ? n : k + 2;
      blank(i, k);
      i = k;
      continue;
    }
    if (c == 'R' && i + 1 < n && src[i + 1] == '"' && (i == 0 || !IsIdentChar(src[i - 1]))) {
      const size_t paren = src.find('(', i + 2);
      if (paren != std::string::npos) {
        std::string end(1, ')');  // the raw string's closing sequence: )DELIMITER"
        end.append(src, i + 2, paren - i - 2);
        end.push_back('"');
        size_t k = src.find(end, paren + 1);
        k = k == std::string::npos ? n : k + end.size();
        blank(i, k);
        i = k;
        continue;
      }
    }
    if (c == '"' || (c == '\'' && !(i > 0 && IsIdentChar(src[i - 1])))) {  // 1'000 is a number
      size_t k = i + 1;
      while (k < n && src[k] != c && src[k] != '\n') k += src[k] == '\\' ? 2 : 1;
      blank(i, k + 1);
      i = k + 1;
      continue;
    }
    ++i;
  }
  return out;
}

// `header` without a leading "template <...>".
std::string WithoutTemplatePrefix(const std::string& header) {
  if (header.rfind("template", 0) != 0) return header;
  const size_t lt = header.find('<');
  if (lt == std::string::npos) return header;
  int depth = 0;
  for (size_t k = lt; k < header.size(); ++k) {
    if (header[k] == '<') ++depth;
    if (header[k] == '>' && --depth == 0) return header.substr(k + 1);
  }
  return header;
}

bool HasScopeKeyword(const std::string& text) {
  for (const char* kw : {"namespace", "class", "struct", "union", "enum"}) {
    const std::string k = kw;
    for (size_t at = text.find(k); at != std::string::npos; at = text.find(k, at + 1)) {
      const bool start_ok = at == 0 || !IsIdentChar(text[at - 1]);
      const size_t end = at + k.size();
      const bool end_ok = end >= text.size() || !IsIdentChar(text[end]);
      if (start_ok && end_ok) return true;
    }
  }
  return false;
}

// The declared name before the parameter list ("Tracker::Step", "operator()").
std::string FunctionName(const std::string& decl) {
  const size_t paren = decl.find('(');
  std::string before = decl.substr(0, paren);
  while (!before.empty() && std::isspace(static_cast<unsigned char>(before.back())))
    before.pop_back();
  size_t start = before.size();
  while (start > 0 &&
         (IsIdentChar(before[start - 1]) || before[start - 1] == ':' || before[start - 1] == '~'))
    --start;
  const std::string name = before.substr(start);
  return name.empty() ? "(lambda)" : name;
}

// Every function body in `src` (C++ source text).
std::vector<FunctionSpan> FunctionSpans(const std::string& src) {
  enum class Scope { kNamespace, kClass, kFunction, kOther };
  struct Open {
    Scope scope;
    int line;
    std::string name;
  };
  const std::string text = Blanked(src);
  std::vector<Open> stack;
  std::vector<FunctionSpan> spans;
  std::string header;  // the declaration text since the last ';', '{' or '}'
  int line = 1;
  bool in_function = false;
  auto recompute = [&] {
    in_function = false;
    for (const Open& o : stack)
      if (o.scope == Scope::kFunction || o.scope == Scope::kOther) in_function = true;
  };
  for (const char c : text) {
    if (c == '\n') {
      ++line;
      header += ' ';
      continue;
    }
    if (c == '{') {
      Open o{Scope::kOther, line, ""};
      if (!in_function) {
        size_t b = header.find_first_not_of(" \t");
        const std::string h =
            WithoutTemplatePrefix(b == std::string::npos ? std::string() : header.substr(b));
        const size_t paren = h.find('(');
        const std::string before = paren == std::string::npos ? h : h.substr(0, paren);
        if (HasScopeKeyword(before)) {
          o.scope = Scope::kClass;
        } else if (paren == std::string::npos) {
          const bool blank = h.find_first_not_of(" \t") == std::string::npos;
          o.scope =
              blank || h.find("extern") != std::string::npos ? Scope::kNamespace : Scope::kOther;
        } else {
          o.scope = Scope::kFunction;
          o.name = FunctionName(h);
        }
      }
      stack.push_back(o);
      recompute();
      header.clear();
      continue;
    }
    if (c == '}') {
      if (!stack.empty()) {
        const Open o = stack.back();
        stack.pop_back();
        if (o.scope == Scope::kFunction) spans.push_back({o.name, o.line, line});
        recompute();
      }
      header.clear();
      continue;
    }
    if (c == ';') {
      header.clear();
      continue;
    }
    header += c;
  }
  return spans;
}

// "FILE:LINE: NAME is N lines (> max)" for every function under root longer than max_lines.
std::vector<std::string> LongFunctions(const std::filesystem::path& root, int max_lines) {
  std::vector<std::string> hits;
  for (const std::filesystem::path& file : aw::test::CppSourceFiles(root)) {
    std::ifstream in(file);
    std::stringstream ss;
    ss << in.rdbuf();
    for (const FunctionSpan& f : FunctionSpans(ss.str()))
      if (f.lines() > max_lines)
        hits.push_back(file.string() + ":" + std::to_string(f.open_line) + ": " + f.name + " is " +
                       std::to_string(f.lines()) + " lines (> " + std::to_string(max_lines) + ")");
  }
  return hits;
}

TEST(FunctionLength, NoCoreFunctionIsLongerThan150Lines) {
  const auto core = std::filesystem::path(aw::test::SourceDir()) / "core";
  ASSERT_TRUE(std::filesystem::is_directory(core));
  const auto hits = LongFunctions(core, kMaxFunctionLines);
  std::string report;
  for (const auto& h : hits) report += h + "\n";
  EXPECT_TRUE(hits.empty()) << "split these into named steps:\n" << report;
}

// The scan finds what it is meant to: free and member functions, inline member functions, a
// function whose comments, strings and preprocessor lines hold braces; not namespaces, classes,
// enums or initialisers.
TEST(FunctionLength, ScanMeasuresFunctionsAndSkipsOtherBraces) {
  const std::string src =
      "#include <x>\n"                                   // 1
      "namespace aw {\n"                                 // 2
      "struct S : Base {\n"                              // 3
      "  int Inline() const {\n"                         // 4
      "    return 1;\n"                                  // 5
      "  }\n"                                            // 6
      "  int x{0};\n"                                    // 7
      "};\n"                                             // 8
      "enum class E : int { kA, kB };\n"                 // 9
      "const int kTable[] = {1, 2, 3};\n"                // 10
      "template <class T>\n"                             // 11
      "void S::Long(T t) {\n"                            // 12
      "  // a } in a comment\n"                          // 13
      "  const char* s = \"} {\";\n"                     // 14
      "  char c = '}';\n"                                // 15
      "#define BRACE }\n"                                // 16
      "  auto f = [&](int i) { if (i) { return; } };\n"  // 17
      "  /* { */\n"                                      // 18
      "}\n"                                              // 19
      "}  // namespace aw\n";                            // 20
  const std::vector<FunctionSpan> spans = FunctionSpans(src);
  ASSERT_EQ(spans.size(), 2u);
  EXPECT_EQ(spans[0].name, "Inline");
  EXPECT_EQ(spans[0].open_line, 4);
  EXPECT_EQ(spans[0].lines(), 3);
  EXPECT_EQ(spans[1].name, "S::Long");
  EXPECT_EQ(spans[1].open_line, 12);
  EXPECT_EQ(spans[1].close_line, 19);
  EXPECT_EQ(spans[1].lines(), 8);
}

TEST(FunctionLength, ReportsAFunctionOverTheLimitWithItsFileAndLine) {
  aw::test::TempDir dir("function_length");
  std::string body;
  for (int i = 0; i < 151; ++i) body += "  ++n;\n";
  std::ofstream(dir / "long.cpp") << "int Short() { return 0; }\n"
                                  << "int Long(int n) {\n"
                                  << body << "  return n;\n}\n";
  const auto hits = LongFunctions(dir.path(), kMaxFunctionLines);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NE(hits[0].find("long.cpp:2: Long is 154 lines (> 150)"), std::string::npos) << hits[0];
  EXPECT_TRUE(LongFunctions(dir.path(), 154).empty());
}

}  // namespace
