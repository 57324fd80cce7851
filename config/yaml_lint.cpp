#include "config/yaml_lint.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <map>
#include <sstream>

namespace cncfnn::config {
namespace {

// Walks parser events, tracking the key path and the keys of each open mapping.
class LintHandler : public YAML::EventHandler {
 public:
  LintHandler(const std::string& text, const std::string& file, std::vector<ConfigProblem>& out)
      : text_(text), file_(file), out_(out) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { node(mark, nullptr); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { node(mark, nullptr); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string& value) override {
    check_quote(mark, value);
    node(mark, &value);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    push(mark, false);
  }
  void OnSequenceEnd() override { frames_.pop_back(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    push(mark, true);
  }
  void OnMapEnd() override { frames_.pop_back(); }

 private:
  struct Frame {
    bool is_map = false;
    bool expecting_key = true;
    std::string path;
    std::string current_key;
    std::size_t index = 0;
    std::map<std::string, int> key_lines;  // key -> 1-based line of first definition
  };

  // Path of the node about to be reported as a value of the top frame.
  std::string child_path() const {
    if (frames_.empty()) return "";
    const Frame& f = frames_.back();
    if (f.is_map) return f.path.empty() ? f.current_key : f.path + "." + f.current_key;
    return f.path + "[" + std::to_string(f.index) + "]";
  }

  // A node (scalar, null, alias or collection start) appears in the top frame.
  // Returns true if it is a mapping key.
  bool advance(const YAML::Mark& mark, const std::string* scalar) {
    if (frames_.empty()) return false;
    Frame& f = frames_.back();
    if (!f.is_map) {
      return false;
    }
    if (f.expecting_key) {
      f.expecting_key = false;
      f.current_key = scalar != nullptr ? *scalar : std::string("?");
      if (scalar != nullptr) {
        const std::string path = child_path();
        auto [it, inserted] = f.key_lines.emplace(*scalar, mark.line + 1);
        if (!inserted) {
          add(mark, path + ": duplicate key (first defined at line " + std::to_string(it->second) + ")");
        }
      }
      return true;
    }
    f.expecting_key = true;
    return false;
  }

  void after_value() {
    if (!frames_.empty() && !frames_.back().is_map) ++frames_.back().index;
  }

  void node(const YAML::Mark& mark, const std::string* scalar) {
    if (advance(mark, scalar)) return;
    after_value();
  }

  void push(const YAML::Mark& mark, bool is_map) {
    Frame f;
    f.is_map = is_map;
    if (!frames_.empty()) {
      Frame& top = frames_.back();
      const bool is_key = top.is_map && top.expecting_key;
      f.path = is_key ? child_path() + "?" : child_path();
      advance(mark, nullptr);
      after_value();
    }
    frames_.push_back(std::move(f));
  }

  void check_quote(const YAML::Mark& mark, const std::string&) {
    if (mark.pos < 0 || static_cast<std::size_t>(mark.pos) >= text_.size()) return;
    const std::size_t start = static_cast<std::size_t>(mark.pos);
    const char q = text_[start];
    if (q != '"' && q != '\'') return;
    for (std::size_t i = start + 1; i < text_.size(); ++i) {
      const char c = text_[i];
      if (q == '"' && c == '\\') {
        ++i;  // escaped character
      } else if (c == q) {
        if (q == '\'' && i + 1 < text_.size() && text_[i + 1] == '\'') {
          ++i;  // '' is an escaped single quote
        } else {
          return;
        }
      }
    }
    std::string what = "unterminated quoted string (no closing ";
    what += q;
    what += " before end of file)";
    const std::string path = child_path_for_quote();
    add(mark, path.empty() ? what : path + ": " + what);
  }

  std::string child_path_for_quote() const {
    if (frames_.empty()) return "";
    const Frame& f = frames_.back();
    if (f.is_map && f.expecting_key) return f.path;
    return child_path();
  }

  void add(const YAML::Mark& mark, std::string message) {
    out_.push_back(ConfigProblem{file_, mark.line + 1, mark.column + 1, std::move(message)});
  }

  const std::string& text_;
  const std::string& file_;
  std::vector<ConfigProblem>& out_;
  std::vector<Frame> frames_;
};

}  // namespace

std::vector<ConfigProblem> lint_yaml(const std::string& text, const std::string& file) {
  std::vector<ConfigProblem> problems;
  std::istringstream in(text);
  try {
    YAML::Parser parser(in);
    LintHandler handler(text, file, problems);
    if (parser.HandleNextDocument(handler)) {
      if (parser.HandleNextDocument(handler)) {
        problems.push_back(ConfigProblem{file, 0, 0, "more than one YAML document; expected exactly one"});
      }
    }
  } catch (const YAML::Exception& e) {
    // yaml-cpp's mark is 0-based; msg is the text without its own position prefix.
    problems.push_back(ConfigProblem{file, e.mark.line + 1, e.mark.column + 1, "YAML syntax error: " + e.msg});
  }
  return problems;
}

}  // namespace cncfnn::config
