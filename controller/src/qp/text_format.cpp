#include "odilab/controller/qp/text_format.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "odilab/core/error.hpp"

namespace odilab::controller::qp {
namespace {

struct Token {
  std::string text;
  int line = 0;
};

class TokenReader {
 public:
  TokenReader(std::istream& in, std::string source) : source_(std::move(source)) {
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos) {
        if (number_of_tokens_ == 0 && name_.empty()) {
          std::istringstream comment(line.substr(hash + 1));
          comment >> name_;
        }
        line.resize(hash);
      }
      std::istringstream words(line);
      std::string word;
      while (words >> word) {
        tokens_.push_back({word, number});
        ++number_of_tokens_;
      }
    }
    last_line_ = number;
  }

  const std::string& name() const { return name_; }

  [[noreturn]] void fail(int line, const std::string& value, const std::string& allowed) const {
    throw core::InvalidInput(fmt::format("{} line {}", source_, line), fmt::format("'{}'", value),
                             allowed);
  }

  const Token& next(const std::string& expected) {
    if (position_ >= tokens_.size()) {
      fail(last_line_, "end of file", expected);
    }
    return tokens_[position_++];
  }

  void expect_keyword(const std::string& keyword) {
    const Token& t = next(fmt::format("keyword '{}'", keyword));
    if (t.text != keyword) {
      fail(t.line, t.text, fmt::format("keyword '{}'", keyword));
    }
  }

  double number(const std::string& what, bool allow_infinite, bool allow_nan = false) {
    const Token& t = next(fmt::format("a number ({})", what));
    double value = 0.0;
    const char* first = t.text.data();
    const char* last = first + t.text.size();
    const auto [end, error] = std::from_chars(first, last, value);
    if (error != std::errc() || end != last) {
      fail(t.line, t.text, fmt::format("a number ({})", what));
    }
    if ((std::isnan(value) && !allow_nan) || (std::isinf(value) && !allow_infinite)) {
      fail(t.line, t.text,
           fmt::format("a {} number ({})", allow_infinite ? "non-NaN" : "finite", what));
    }
    return value;
  }

  int count(const std::string& keyword) {
    expect_keyword(keyword);
    const Token& t = next(fmt::format("the count after '{}'", keyword));
    int value = -1;
    const auto [end, error] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), value);
    if (error != std::errc() || end != t.text.data() + t.text.size() || value < 0) {
      fail(t.line, t.text, fmt::format("a nonnegative integer after '{}'", keyword));
    }
    return value;
  }

  bool at_end() const { return position_ >= tokens_.size(); }
  std::size_t remaining() const { return tokens_.size() - position_; }
  const Token& peek() const { return tokens_[position_]; }

 private:
  std::string source_;
  std::string name_;
  std::vector<Token> tokens_;
  std::size_t number_of_tokens_ = 0;
  std::size_t position_ = 0;
  int last_line_ = 0;
};

Eigen::MatrixXd read_matrix(TokenReader& reader, const std::string& block, int rows, int cols,
                            bool allow_infinite) {
  reader.expect_keyword(block);
  // A block with more entries than the file has tokens left is read (and checked) without
  // being stored: the read then fails at the end of the file as usual, instead of allocating
  // rows x cols first (a huge count in a short file asked for terabytes). A block without
  // columns holds no numbers, whatever its number of rows: no loop over them (a huge m with
  // n = 0 spun for seconds).
  const bool fits =
      static_cast<std::uint64_t>(rows) * static_cast<std::uint64_t>(cols) <= reader.remaining();
  Eigen::MatrixXd m(fits ? rows : 0, fits ? cols : 0);
  for (int i = 0; i < rows && cols > 0; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double value =
          reader.number(fmt::format("entry ({},{}) of block {}, {} x {}", i, j, block, rows, cols),
                        allow_infinite);
      if (fits) {
        m(i, j) = value;
      }
    }
  }
  return m;
}

Eigen::VectorXd read_vector(TokenReader& reader, const std::string& block, int size,
                            bool allow_infinite) {
  return read_matrix(reader, block, 1, size, allow_infinite).transpose();
}

std::string number_text(double value) {
  if (std::isinf(value)) {
    return value > 0 ? "inf" : "-inf";
  }
  return fmt::format("{:.17g}", value);
}

void write_row(std::ostream& out, const auto& values) {
  for (Eigen::Index j = 0; j < values.size(); ++j) {
    out << (j == 0 ? "" : " ") << number_text(values(j));
  }
  out << '\n';
}

}  // namespace

TextProblem read_text_problem(std::istream& in, const std::string& source) {
  TokenReader reader(in, source);
  const int n = reader.count("n");
  const int m = reader.count("m");
  TextProblem result;
  result.name = reader.name();
  if (!reader.at_end() && reader.peek().text == "opt_cost") {
    reader.expect_keyword("opt_cost");
    const double reference = reader.number("opt_cost", true, true);
    if (!std::isnan(reference)) {
      result.reference_cost = reference;
    }
  }
  const Eigen::MatrixXd P = read_matrix(reader, "P", n, n, false);
  const Eigen::VectorXd q = read_vector(reader, "q", n, false);
  result.cost_offset = read_vector(reader, "r", 1, false)(0);
  const Eigen::MatrixXd C = read_matrix(reader, "C", m, n, false);
  const Eigen::VectorXd l = read_vector(reader, "l", m, true);
  const Eigen::VectorXd u = read_vector(reader, "u", m, true);
  const Eigen::VectorXd lb = read_vector(reader, "lb", n, true);
  const Eigen::VectorXd ub = read_vector(reader, "ub", n, true);
  if (!reader.at_end()) {
    reader.fail(reader.peek().line, reader.peek().text, "end of file after block ub");
  }
  int n_eq = 0;
  for (int i = 0; i < m; ++i) {
    n_eq += (l(i) == u(i) && std::isfinite(l(i))) ? 1 : 0;
  }
  Problem& p = result.problem;
  p = Problem::zeros(n, n_eq, m - n_eq);
  p.H = P;
  p.g = q;
  p.lb = lb;
  p.ub = ub;
  int eq = 0;
  int row = 0;
  for (int i = 0; i < m; ++i) {
    if (l(i) == u(i) && std::isfinite(l(i))) {
      p.A_eq.row(eq) = C.row(i);
      p.b_eq(eq++) = l(i);
    } else {
      p.C.row(row) = C.row(i);
      p.l(row) = l(i);
      p.u(row++) = u(i);
    }
  }
  return result;
}

TextProblem read_text_problem_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw core::InvalidInput("FILE", path, "an existing, readable QP text file (no such file)");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw core::InvalidInput("FILE", path, "a QP text file, not a directory");
  }
  errno = 0;
  std::ifstream in(path);
  if (!in) {
    // It exists and is no folder, so the open failed on permissions (or an I/O error).
    const int error = errno;
    throw core::InvalidInput("FILE", path,
                             fmt::format("a readable QP text file (this one cannot be read: {})",
                                         error != 0 ? std::strerror(error) : "the open failed"));
  }
  return read_text_problem(in, path);
}

void write_text_problem(std::ostream& out, const Problem& p, std::string_view name,
                        double cost_offset, std::optional<double> reference_cost) {
  const Eigen::Index n = p.g.size();
  const Eigen::Index n_eq = p.b_eq.size();
  const Eigen::Index m = n_eq + p.l.size();
  out << "# " << name
      << "  min 0.5 x^T P x + q^T x + r  s.t.  l <= C x <= u,  lb <= x <= ub   (inf = unbounded)\n";
  out << "n " << n << " m " << m;
  if (reference_cost) {
    out << " opt_cost " << number_text(*reference_cost);
  }
  out << "\nP\n";
  for (Eigen::Index i = 0; i < n; ++i) {
    write_row(out, p.H.row(i));
  }
  out << "q\n";
  write_row(out, p.g);
  out << "r\n" << number_text(cost_offset) << "\nC\n";
  for (Eigen::Index i = 0; i < n_eq; ++i) {
    write_row(out, p.A_eq.row(i));
  }
  for (Eigen::Index i = 0; i < p.l.size(); ++i) {
    write_row(out, p.C.row(i));
  }
  Eigen::VectorXd l(m);
  Eigen::VectorXd u(m);
  l << p.b_eq, p.l;
  u << p.b_eq, p.u;
  out << "l\n";
  write_row(out, l);
  out << "u\n";
  write_row(out, u);
  out << "lb\n";
  write_row(out, p.lb);
  out << "ub\n";
  write_row(out, p.ub);
}

}  // namespace odilab::controller::qp
