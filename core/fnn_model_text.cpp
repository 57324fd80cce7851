#include "core/fnn_model_text.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <vector>

namespace cncfnn::core {

namespace {

constexpr std::string_view kMagic = "cncfnn-model";

// Appends the parts in order. (GCC 12 warns falsely, -Wrestrict, on chains of
// `"literal" + std::string` at -O3; appending avoids it.)
template <typename... Parts>
std::string cat(const Parts&... parts) {
  std::string s;
  (s.append(std::string_view(parts)), ...);
  return s;
}

// A word of the file as a message shows it: bytes that are not printable
// ASCII as \xNN (a damaged file must not put control bytes into a log), at
// most 40 characters.
std::string shown(std::string_view w) {
  std::string s;
  for (const char ch : w.substr(0, 40)) {
    const auto b = static_cast<unsigned char>(ch);
    if (b >= 0x20 && b < 0x7f) {
      s += ch;
    } else {
      std::array<char, 8> hex{};
      std::snprintf(hex.data(), hex.size(), "\\x%02x", b);
      s += hex.data();
    }
  }
  if (w.size() > 40) s += "...";
  return s;
}

void put(std::string& s, double v) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::general, 17);
  s += ' ';
  s.append(buf.data(), r.ptr);
}

template <typename Row>
void put_row(std::string& s, const Row& row) {
  for (Eigen::Index c = 0; c < row.size(); ++c) put(s, row(c));
}

class Parser {
 public:
  Parser(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw ModelFormatError(cat(source_, ":", std::to_string(line_no_), ": ", what));
  }

  /// Next line split into words; false at end of text.
  bool next() {
    if (pos_ >= text_.size()) return false;
    const auto end = text_.find('\n', pos_);
    if (end == std::string_view::npos) {
      fail("last line has no newline (file truncated?)");
    }
    line_start_ = pos_;
    const std::string_view line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++line_no_;
    words_.clear();
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && line[i] == ' ') ++i;
      const std::size_t j = line.find(' ', i);
      const std::size_t stop = j == std::string_view::npos ? line.size() : j;
      if (stop > i) words_.push_back(line.substr(i, stop - i));
      i = stop;
    }
    if (words_.empty()) fail("empty line");
    return true;
  }

  void expect_line(std::string_view key) {
    if (!next()) fail(cat("file ends before '", key, "' (truncated?)"));
    if (words_[0] != key) fail(cat("expected '", key, "', found '", shown(words_[0]), "'"));
  }

  void expect_count(std::size_t n) const {
    if (words_.size() != n) {
      fail(cat("'", shown(words_[0]), "' has ", std::to_string(words_.size() - 1), " values, expected ",
               std::to_string(n - 1)));
    }
  }

  /// Word i of the line; a line too short for it is this line's error (never
  /// an index past the words).
  [[nodiscard]] std::string_view word(std::size_t i) const {
    if (i >= words_.size()) {
      fail(cat("'", shown(words_[0]), "' has ", std::to_string(words_.size() - 1), " values, expected at least ",
               std::to_string(i)));
    }
    return words_[i];
  }

  /// The row index after the key ("centre <i> ..."), which must be `want`;
  /// `what` names it in messages ("input", "output", "term").
  void index(long want, std::string_view what) const {
    if (words_.size() < 2) {
      fail(cat("'", shown(words_[0]), "' has no ", what, " index (expected '", shown(words_[0]), " ",
               std::to_string(want), " <values>')"));
    }
    if (integer(1, want, want) != want) fail(cat("'", shown(words_[0]), "' rows out of order"));
  }

  /// Any double, NaN and infinities included (callers that need a finite
  /// value use finite()). Subnormal values are numbers; magnitudes past the
  /// double range (from_chars: result_out_of_range) are named as such.
  [[nodiscard]] double number(std::size_t i) const {
    const auto w = word(i);
    double v = 0.0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (r.ec == std::errc::result_out_of_range && r.ptr == w.data() + w.size()) {
      fail(cat("'", shown(w), "' is out of the range of a double"));
    }
    if (r.ec != std::errc() || r.ptr != w.data() + w.size()) {
      fail(cat("'", shown(w), "' is not a number"));
    }
    return v;
  }

  /// Value `c` of this line's row (word i): a finite number.
  [[nodiscard]] double finite(std::size_t i, std::size_t c) const {
    const double v = number(i);
    if (!std::isfinite(v)) {
      fail(cat("'", shown(words_[0]), "' value ", std::to_string(c), " = ", shown(words_[i]), ": must be finite"));
    }
    return v;
  }

  [[nodiscard]] long integer(std::size_t i, long lo, long hi) const {
    const auto w = word(i);
    long v = 0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (r.ec == std::errc::result_out_of_range) {
      fail(cat(shown(words_[0]), " value ", shown(w), " must be in [", std::to_string(lo), ", ",
               std::to_string(hi), "]"));
    }
    if (r.ec != std::errc() || r.ptr != w.data() + w.size()) fail(cat("'", shown(w), "' is not an integer"));
    if (v < lo || v > hi) {
      fail(cat(shown(words_[0]), " value ", std::to_string(v), " must be in [", std::to_string(lo), ", ",
               std::to_string(hi), "]"));
    }
    return v;
  }

  /// The row's values from word `first` on, each finite.
  template <typename Row>
  void read_row(Row&& row, std::size_t first) const {
    const auto want = static_cast<std::size_t>(row.size());
    if (words_.size() != first + want) {
      fail(cat("'", shown(words_[0]), "' has ", std::to_string(words_.size() - first), " values, expected ",
               std::to_string(want)));
    }
    for (Eigen::Index c = 0; c < row.size(); ++c) {
      row(c) = finite(first + static_cast<std::size_t>(c), static_cast<std::size_t>(c));
    }
  }

  [[nodiscard]] std::size_t word_count() const { return words_.size(); }
  [[nodiscard]] std::size_t line_start() const { return line_start_; }
  [[nodiscard]] bool at_end() const { return pos_ >= text_.size(); }

 private:
  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;
  std::size_t line_start_ = 0;
  int line_no_ = 0;
  std::vector<std::string_view> words_;
};

LearningPhase phase_from(std::string_view w, const Parser& p) {
  for (auto ph : {LearningPhase::kFrozen, LearningPhase::kEbp, LearningPhase::kSn, LearningPhase::kConverged}) {
    if (w == std::string_view(ph == LearningPhase::kFrozen   ? "frozen"
                              : ph == LearningPhase::kEbp    ? "ebp"
                              : ph == LearningPhase::kSn     ? "sn"
                                                             : "converged")) {
      return ph;
    }
  }
  p.fail("unknown learning phase '" + shown(w) + "' (allowed: frozen, ebp, sn, converged)");
}

// Version 1: one word for every input. Version 2: one kind per input, comma
// separated ("gaussian,fnn5").
void read_memberships(const Parser& p, long version, FnnShape& shape) {
  const std::string_view list = p.word(5);
  const std::string allowed = "(allowed: gaussian, fnn5)";
  if (version == 1) {
    MembershipKind kind{};
    if (!membership_from_string(list, kind)) {
      p.fail(cat("unknown membership '", shown(list), "' ", allowed));
    }
    shape.membership = kind;  // all inputs
    return;
  }
  int count = 0;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = list.find(',', start);
    const std::size_t stop = comma == std::string_view::npos ? list.size() : comma;
    const std::string_view word = list.substr(start, stop - start);
    MembershipKind kind{};
    if (!membership_from_string(word, kind)) {
      p.fail(cat("unknown membership '", shown(word), "' in '", shown(list), "' ", allowed));
    }
    if (count < shape.inputs) shape.membership.set(count, kind);
    ++count;
    start = stop + 1;
  }
  if (count != shape.inputs) {
    p.fail(cat("membership '", shown(list), "' has ", std::to_string(count), " kinds for ", std::to_string(shape.inputs),
               " inputs (one per input, comma separated, each of: gaussian, fnn5)"));
  }
}

// fnn5_anchor <r> <x_lo> <x_hi>: one line per w23 row, in order, the first
// already read. Each value finite and in the term's interval [-2, 2] (as
// (x - centre) / sigma; rounding of up to 1e-9 allowed, FnnParams::anchors_valid).
void read_anchors(Parser& p, const FnnShape& shape, FnnParams& params) {
  if (!shape.any_fnn5()) p.fail("'fnn5_anchor' in a model without FNN5 inputs (membership is all gaussian)");
  const long rows = static_cast<long>(params.fnn5_anchor.rows());
  for (long r = 0; r < rows; ++r) {
    if (r > 0) p.expect_line("fnn5_anchor");
    p.expect_count(4);
    if (p.integer(1, r, r) != r) p.fail("fnn5_anchor rows out of order");
    for (std::size_t c = 0; c < 2; ++c) {
      const double v = p.number(2 + c);
      if (!(std::abs(v) <= 2.0 + 1e-9)) {
        p.fail(cat("fnn5_anchor ", std::to_string(r), " ", c == 0 ? "x_lo" : "x_hi", " = ", shown(p.word(2 + c)),
                   ": must be finite and in [-2, 2] ((x - centre) / sigma on the term's interval)"));
      }
      params.fnn5_anchor(r, static_cast<Eigen::Index>(c)) = v;
    }
  }
}

std::string_view phase_name(LearningPhase ph) {
  switch (ph) {
    case LearningPhase::kFrozen: return "frozen";
    case LearningPhase::kEbp: return "ebp";
    case LearningPhase::kSn: return "sn";
    case LearningPhase::kConverged: return "converged";
  }
  return "ebp";
}

}  // namespace

std::uint32_t crc32(std::string_view bytes) noexcept {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const char ch : bytes) {
    crc ^= static_cast<std::uint8_t>(ch);
    for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xFFFFFFFFu;
}

std::string model_to_text(const FnnModel& m) {
  m.validate();
  std::string s;
  s.append(kMagic).append(" ").append(std::to_string(kModelFormatVersion)).append("\n");
  s.append("shape ").append(std::to_string(m.shape.inputs)).append(" ");
  s.append(std::to_string(m.shape.terms)).append(" ").append(std::to_string(m.shape.outputs));
  s.append(" ").append(to_string(m.shape.tnorm)).append(" ").append(membership_list(m.shape));
  s.append("\n");
  s += "wa";
  put_row(s, m.params.wa);
  s += "\n";
  for (int i = 0; i < m.shape.inputs; ++i) {
    s += "centre " + std::to_string(i);
    put_row(s, m.params.centre.row(i));
    s += "\nsigma " + std::to_string(i);
    put_row(s, m.params.sigma.row(i));
    s += "\n";
  }
  if (m.shape.any_fnn5()) {
    for (Eigen::Index r = 0; r < m.params.w23.rows(); ++r) {
      s.append("w23 ").append(std::to_string(r));
      put_row(s, m.params.w23.row(r));
      s += "\n";
    }
    // The eq. (22) anchors, if located (validate(): a row is both NaN or both
    // finite); all rows or none, so a partly located network writes none.
    if (m.params.fnn5_anchor.allFinite()) {
      for (Eigen::Index r = 0; r < m.params.fnn5_anchor.rows(); ++r) {
        s.append("fnn5_anchor ").append(std::to_string(r));
        put_row(s, m.params.fnn5_anchor.row(r));
        s += "\n";
      }
    }
  }
  s += "wf";
  put_row(s, m.params.wf);
  s += "\n";
  for (int k = 0; k < m.shape.outputs; ++k) {
    s += "we " + std::to_string(k);
    put_row(s, m.params.we.row(k));
    s += "\nwe_initial " + std::to_string(k);
    put_row(s, m.we_initial.row(k));
    s += "\n";
  }
  s.append("learner ").append(phase_name(m.learner.phase));
  put(s, m.learner.cost_filtered);
  s.append(" ").append(std::to_string(m.learner.updates));
  if (m.shape.any_fnn5()) s.append(" ").append(std::to_string(m.learner.fnn5_next_term));
  s += "\n";
  for (std::size_t k = 0; k < m.covariance.size(); ++k) {
    for (Eigen::Index r = 0; r < m.covariance[k].rows(); ++r) {
      s.append("covariance ").append(std::to_string(k)).append(" ").append(std::to_string(r));
      put_row(s, m.covariance[k].row(r));
      s += "\n";
    }
  }
  std::array<char, 16> hex{};
  std::snprintf(hex.data(), hex.size(), "%08x", crc32(s));
  s.append("crc32 ").append(hex.data()).append("\n");
  return s;
}

FnnModel model_from_text(std::string_view text, std::string_view source) {
  Parser p(text, source);
  if (text.empty()) p.fail("file is empty");
  p.expect_line(kMagic);
  p.expect_count(2);
  const long version = p.integer(1, 0, 1000000);
  if (version < 1 || version > kModelFormatVersion) {
    p.fail("format version " + std::to_string(version) + " is not supported (this build reads versions 1 to " +
           std::to_string(kModelFormatVersion) + ")");
  }
  FnnModel m;
  p.expect_line("shape");
  p.expect_count(6);
  m.shape.inputs = static_cast<int>(p.integer(1, 1, 4));
  m.shape.terms = static_cast<int>(p.integer(2, 2, 15));
  m.shape.outputs = static_cast<int>(p.integer(3, 1, 8));
  if (p.word(4) == "min") {
    m.shape.tnorm = TNorm::kMin;
  } else if (p.word(4) == "product") {
    m.shape.tnorm = TNorm::kProduct;
  } else {
    p.fail("unknown t-norm '" + shown(p.word(4)) + "' (allowed: min, product)");
  }
  read_memberships(p, version, m.shape);
  try {
    m.shape.validate();
  } catch (const std::invalid_argument& e) {
    p.fail(e.what());
  }
  const int n = m.shape.inputs, k_out = m.shape.outputs, s = m.shape.rules();
  m.params = FnnParams(m.shape);
  m.we_initial = Eigen::MatrixXd::Zero(k_out, s);
  p.expect_line("wa");
  p.read_row(m.params.wa, 1);
  for (int i = 0; i < n; ++i) {
    p.expect_line("centre");
    p.index(i, "input");
    p.read_row(m.params.centre.row(i), 2);
    p.expect_line("sigma");
    p.index(i, "input");
    p.read_row(m.params.sigma.row(i), 2);
    for (int j = 0; j < m.shape.terms; ++j) {
      if (!(m.params.sigma(i, j) > 0.0)) {
        p.fail(cat("'sigma' value ", std::to_string(j), " = ", shown(p.word(2 + static_cast<std::size_t>(j))),
                   ": a width must be > 0"));
      }
    }
  }
  if (m.shape.any_fnn5()) {
    const long rows = static_cast<long>(m.params.w23.rows());
    for (long r = 0; r < rows; ++r) {
      p.expect_line("w23");
      p.index(r, "term");
      p.read_row(m.params.w23.row(r), 2);
    }
  }
  // Optional FNN5 anchors (absent: NaN, located when the model is loaded).
  if (!p.next()) p.fail("file ends before 'wf' (truncated?)");
  if (p.word(0) == "fnn5_anchor") {
    read_anchors(p, m.shape, m.params);
    p.expect_line("wf");
  } else if (p.word(0) != "wf") {
    p.fail(cat("expected '", m.shape.any_fnn5() ? "fnn5_anchor' or 'wf" : "wf", "', found '", shown(p.word(0)), "'"));
  }
  p.read_row(m.params.wf, 1);
  for (int k = 0; k < k_out; ++k) {
    p.expect_line("we");
    p.index(k, "output");
    p.read_row(m.params.we.row(k), 2);
    p.expect_line("we_initial");
    p.index(k, "output");
    p.read_row(m.we_initial.row(k), 2);
  }
  p.expect_line("learner");
  const long fnn5_terms = static_cast<long>(m.params.w23.rows());
  if (m.shape.any_fnn5() && p.word_count() == 5) {
    m.learner.fnn5_next_term = static_cast<int>(p.integer(4, 0, fnn5_terms - 1));
  } else {
    p.expect_count(4);  // the next FNN5 term is optional (absent: 0)
  }
  m.learner.phase = phase_from(p.word(1), p);
  m.learner.cost_filtered = p.number(2);
  // NaN would keep the learner in EBP for ever (no phase comparison is true).
  if (!(std::isfinite(m.learner.cost_filtered) && m.learner.cost_filtered >= 0.0)) {
    p.fail(cat("learner cost_filtered = ", shown(p.word(2)), ": must be finite and >= 0"));
  }
  m.learner.updates = static_cast<std::uint64_t>(p.integer(3, 0, 0x7fffffffffffffffL));
  // Covariance rows (optional), then the checksum.
  if (!p.next()) p.fail("file ends before 'crc32' (truncated?)");
  if (p.word(0) == "covariance") {
    for (int k = 0; k < k_out; ++k) {
      Eigen::MatrixXd q(s, s);
      for (int r = 0; r < s; ++r) {
        if (k != 0 || r != 0) p.expect_line("covariance");
        p.expect_count(static_cast<std::size_t>(3 + s));
        if (p.integer(1, k, k) != k || p.integer(2, r, r) != r) p.fail("covariance rows out of order");
        p.read_row(q.row(r), 3);
      }
      m.covariance.push_back(std::move(q));
    }
    p.expect_line("crc32");
  } else if (p.word(0) != "crc32") {
    p.fail("expected 'covariance' or 'crc32', found '" + shown(p.word(0)) + "'");
  }
  p.expect_count(2);
  const std::size_t crc_line = p.line_start();
  const std::string_view hex = p.word(1);
  std::uint32_t stored = 0;
  const auto r = std::from_chars(hex.data(), hex.data() + hex.size(), stored, 16);
  if (r.ec != std::errc() || r.ptr != hex.data() + hex.size() || hex.size() != 8) {
    p.fail("crc32 '" + shown(hex) + "' is not 8 hex digits");
  }
  const std::uint32_t actual = crc32(text.substr(0, crc_line));
  if (actual != stored) {
    std::array<char, 96> msg{};
    std::snprintf(msg.data(), msg.size(), "checksum mismatch: file says %08x, content gives %08x", stored, actual);
    p.fail(std::string(msg.data()) + " (file corrupted or edited)");
  }
  if (!p.at_end()) {
    p.next();
    p.fail("unexpected content after the checksum line");
  }
  try {
    m.validate();
  } catch (const std::invalid_argument& e) {
    throw ModelFormatError(std::string(source) + ": " + e.what());
  }
  return m;
}

}  // namespace cncfnn::core
