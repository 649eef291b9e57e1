// The Python expressions xacro evaluates in ${...}: numbers, strings and booleans; arithmetic,
// comparisons, and/or/not, `a if c else b`, and the math functions xacro puts in scope.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "semap/common/error.hpp"
#include "xacro.hpp"

namespace semap::simulate {
namespace {

struct Value {
  enum class Kind { Number, Text, Boolean } kind = Kind::Number;
  double number = 0;
  std::string text;
  bool boolean = false;
};

Value number(double v) { return {Value::Kind::Number, v, {}, false}; }
Value text(std::string s) { return {Value::Kind::Text, 0, std::move(s), false}; }
Value boolean(bool b) { return {Value::Kind::Boolean, 0, {}, b}; }

bool parse_number(const std::string& s, double& v) {
  const char* begin = s.data();
  if (!s.empty() && s.front() == '+') ++begin;
  const auto r = std::from_chars(begin, s.data() + s.size(), v);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// A property's text as xacro reads it: quoted is text, else a number, true or false, else text.
// A name with an underscore stays text (Python would drop it from a number: 1_0 is 10).
Value literal(const std::string& s) {
  if (s.size() >= 2 && s.front() == '\'' && s.back() == '\'') return text(s.substr(1, s.size() - 2));
  double v = 0;
  if (s.find('_') == std::string::npos && parse_number(s, v)) return number(v);
  if (s == "true" || s == "True") return boolean(true);
  if (s == "false" || s == "False") return boolean(false);
  return text(s);
}

bool truthy(const Value& v) {
  switch (v.kind) {
    case Value::Kind::Number:
      return v.number != 0;
    case Value::Kind::Boolean:
      return v.boolean;
    case Value::Kind::Text:
      return !v.text.empty();
  }
  return false;
}

// Numbers and booleans are numbers in arithmetic, as in Python (True + 1 is 2).
bool numeric(const Value& v) { return v.kind != Value::Kind::Text; }
double as_number(const Value& v) { return v.kind == Value::Kind::Boolean ? double(v.boolean) : v.number; }

using Function = std::function<double(const std::vector<double>&)>;
const std::map<std::string, std::pair<int, Function>>& functions() {
  static const std::map<std::string, std::pair<int, Function>> table = {
      {"sin", {1, [](const auto& a) { return std::sin(a[0]); }}},
      {"cos", {1, [](const auto& a) { return std::cos(a[0]); }}},
      {"tan", {1, [](const auto& a) { return std::tan(a[0]); }}},
      {"asin", {1, [](const auto& a) { return std::asin(a[0]); }}},
      {"acos", {1, [](const auto& a) { return std::acos(a[0]); }}},
      {"atan", {1, [](const auto& a) { return std::atan(a[0]); }}},
      {"atan2", {2, [](const auto& a) { return std::atan2(a[0], a[1]); }}},
      {"sqrt", {1, [](const auto& a) { return std::sqrt(a[0]); }}},
      {"exp", {1, [](const auto& a) { return std::exp(a[0]); }}},
      {"log", {1, [](const auto& a) { return std::log(a[0]); }}},
      {"log10", {1, [](const auto& a) { return std::log10(a[0]); }}},
      {"fabs", {1, [](const auto& a) { return std::fabs(a[0]); }}},
      {"abs", {1, [](const auto& a) { return std::fabs(a[0]); }}},
      {"floor", {1, [](const auto& a) { return std::floor(a[0]); }}},
      {"ceil", {1, [](const auto& a) { return std::ceil(a[0]); }}},
      {"round", {1, [](const auto& a) { return std::nearbyint(a[0]); }}},  // Python rounds half to even
      {"int", {1, [](const auto& a) { return std::trunc(a[0]); }}},
      {"float", {1, [](const auto& a) { return a[0]; }}},
      {"radians", {1, [](const auto& a) { return a[0] * M_PI / 180; }}},
      {"degrees", {1, [](const auto& a) { return a[0] * 180 / M_PI; }}},
      {"pow", {2, [](const auto& a) { return std::pow(a[0], a[1]); }}},
      {"hypot", {2, [](const auto& a) { return std::hypot(a[0], a[1]); }}},
      {"min", {-1, [](const auto& a) { return *std::min_element(a.begin(), a.end()); }}},
      {"max", {-1, [](const auto& a) { return *std::max_element(a.begin(), a.end()); }}},
  };
  return table;
}

// Recursive descent in Python's precedence: ternary, or, and, not, comparisons, + -, * / // %,
// unary sign, **, then atoms (numbers, strings, names, calls, parentheses).
class Parser {
 public:
  Parser(const std::string& source, const std::map<std::string, std::string>& scope, int& unbalanced)
      : text_(source), scope_(scope), unbalanced_(unbalanced) {}

  Value parse() {
    Value v = ternary();
    skip();
    while (pos_ < text_.size() && text_[pos_] == ')') {  // the IAS model's stray ')'
      ++unbalanced_;
      ++pos_;
      skip();
    }
    if (pos_ != text_.size()) fail("unexpected '" + text_.substr(pos_, 1) + "'");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const { throw InputError("", "expression ${" + text_ + "}: " + why); }
  void skip() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  static bool name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
  // Whether the next token is `word` (a keyword: not the start of a longer name).
  bool keyword(const char* word) {
    skip();
    const std::size_t n = std::char_traits<char>::length(word);
    if (text_.compare(pos_, n, word) != 0 || (pos_ + n < text_.size() && name_char(text_[pos_ + n]))) return false;
    pos_ += n;
    return true;
  }
  bool symbol(const char* op) {
    skip();
    const std::size_t n = std::char_traits<char>::length(op);
    if (text_.compare(pos_, n, op) != 0) return false;
    pos_ += n;
    return true;
  }
  double need_number(const Value& v, const char* op) const {
    if (!numeric(v)) fail(std::string("'") + op + "' needs numbers, not '" + v.text + "'");
    return as_number(v);
  }

  Value ternary() {
    Value v = or_test();
    const std::size_t before = pos_;
    if (!keyword("if")) return v;
    const Value condition = or_test();
    if (!keyword("else")) {
      pos_ = before;
      fail("'if' without 'else'");
    }
    const Value otherwise = ternary();
    return truthy(condition) ? v : otherwise;
  }
  Value or_test() {
    Value v = and_test();
    while (keyword("or")) {
      const Value rhs = and_test();
      if (!truthy(v)) v = rhs;
    }
    return v;
  }
  Value and_test() {
    Value v = not_test();
    while (keyword("and")) {
      const Value rhs = not_test();
      if (truthy(v)) v = rhs;
    }
    return v;
  }
  Value not_test() { return keyword("not") ? boolean(!truthy(not_test())) : comparison(); }
  Value comparison() {
    Value v = arith();
    Value left = v;
    bool result = true, compared = false;
    for (;;) {
      skip();
      const char* ops[] = {"==", "!=", "<=", ">=", "<", ">"};
      const char* op = nullptr;
      for (const char* o : ops)
        if (symbol(o)) {
          op = o;
          break;
        }
      if (!op) break;
      const Value right = arith();
      result = result && compare(left, right, op);
      compared = true;
      left = right;
    }
    return compared ? boolean(result) : v;
  }
  bool compare(const Value& a, const Value& b, const std::string& op) const {
    if (numeric(a) && numeric(b)) {
      const double x = as_number(a), y = as_number(b);
      return op == "=="   ? x == y
             : op == "!=" ? x != y
             : op == "<"  ? x < y
             : op == ">"  ? x > y
             : op == "<=" ? x <= y
                          : x >= y;
    }
    if (a.kind == Value::Kind::Text && b.kind == Value::Kind::Text)
      return op == "=="   ? a.text == b.text
             : op == "!=" ? a.text != b.text
             : op == "<"  ? a.text < b.text
             : op == ">"  ? a.text > b.text
             : op == "<=" ? a.text <= b.text
                          : a.text >= b.text;
    if (op == "==" || op == "!=") return op == "!=";  // a number is no text
    fail("'" + op + "' between a number and text");
  }
  Value arith() {
    Value v = term();
    for (;;) {
      if (symbol("+")) {
        const Value rhs = term();
        if (v.kind == Value::Kind::Text && rhs.kind == Value::Kind::Text)
          v = text(v.text + rhs.text);
        else
          v = number(need_number(v, "+") + need_number(rhs, "+"));
      } else if (symbol("-")) {
        const Value rhs = term();
        v = number(need_number(v, "-") - need_number(rhs, "-"));
      } else {
        return v;
      }
    }
  }
  Value term() {
    Value v = factor();
    for (;;) {
      const char* op = symbol("//") ? "//" : symbol("*") ? "*" : symbol("/") ? "/" : symbol("%") ? "%" : nullptr;
      if (!op) return v;
      const double x = need_number(v, op), y = need_number(factor(), op);
      if (op[0] != '*' && y == 0) fail("division by zero");
      const std::string o = op;
      v = number(o == "*" ? x * y : o == "/" ? x / y : o == "//" ? std::floor(x / y) : x - y * std::floor(x / y));
    }
  }
  Value factor() {
    if (symbol("-")) return number(-need_number(factor(), "-"));
    if (symbol("+")) return number(need_number(factor(), "+"));
    return power();
  }
  Value power() {
    const Value base = atom();
    if (!symbol("**")) return base;
    return number(std::pow(need_number(base, "**"), need_number(factor(), "**")));
  }
  Value atom() {
    skip();
    if (pos_ >= text_.size()) fail("ends too early");
    const char c = text_[pos_];
    if (c == '(') {
      ++pos_;
      const Value v = ternary();
      if (!symbol(")")) fail("missing ')'");
      return v;
    }
    if (c == '\'' || c == '"') {
      const std::size_t end = text_.find(c, pos_ + 1);
      if (end == std::string::npos) fail("unterminated string");
      const Value v = text(text_.substr(pos_ + 1, end - pos_ - 1));
      pos_ = end + 1;
      return v;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      double v = 0;
      const auto r = std::from_chars(text_.data() + pos_, text_.data() + text_.size(), v);
      if (r.ec != std::errc()) fail("bad number");
      pos_ = std::size_t(r.ptr - text_.data());
      return number(v);
    }
    if (!std::isalpha(static_cast<unsigned char>(c)) && c != '_') fail("unexpected '" + std::string(1, c) + "'");
    const std::size_t start = pos_;
    while (pos_ < text_.size() && (name_char(text_[pos_]) || text_[pos_] == '.')) ++pos_;
    std::string name = text_.substr(start, pos_ - start);
    if (name.rfind("math.", 0) == 0) name = name.substr(5);  // xacro has math's names bare and as math.*
    if (symbol("(")) return call(name);
    if (const auto it = scope_.find(name); it != scope_.end()) return literal(it->second);
    if (name == "True" || name == "true") return boolean(true);
    if (name == "False" || name == "false") return boolean(false);
    if (name == "pi") return number(M_PI);
    if (name == "e") return number(M_E);
    fail("unknown property '" + name + "'");
  }
  Value call(const std::string& name) {
    const auto it = functions().find(name);
    if (it == functions().end()) fail("unknown function '" + name + "'");
    std::vector<double> args;
    if (!symbol(")")) {
      do args.push_back(need_number(ternary(), name.c_str()));
      while (symbol(","));
      if (!symbol(")")) fail("missing ')' after the arguments of " + name);
    }
    const int arity = it->second.first;
    if ((arity >= 0 && int(args.size()) != arity) || args.empty())
      fail(name + " takes " + (arity < 0 ? std::string("one or more") : std::to_string(arity)) + " arguments");
    return number(it->second.second(args));
  }

  const std::string& text_;
  const std::map<std::string, std::string>& scope_;
  int& unbalanced_;
  std::size_t pos_ = 0;
};

std::string format_number(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

}  // namespace

std::string evaluate_expression(const std::string& expression, const std::map<std::string, std::string>& scope,
                                int& unbalanced) {
  // A lone name is substituted as text: "${rpy}" may be "0 0 1.57".
  std::string trimmed = expression;
  trimmed.erase(0, trimmed.find_first_not_of(" \t"));
  trimmed.erase(trimmed.find_last_not_of(" \t") + 1);
  if (const auto it = scope.find(trimmed); it != scope.end()) return it->second;
  const Value v = Parser(expression, scope, unbalanced).parse();
  switch (v.kind) {
    case Value::Kind::Number:
      return format_number(v.number);
    case Value::Kind::Boolean:
      return v.boolean ? "True" : "False";  // Python's str()
    case Value::Kind::Text:
      return v.text;
  }
  return {};
}

std::optional<bool> xacro_condition(const std::string& value) {
  const Value v = literal(value);
  if (v.kind == Value::Kind::Boolean) return v.boolean;
  if (v.kind == Value::Kind::Number && (v.number == 0 || v.number == 1)) return v.number == 1;
  return std::nullopt;
}

}  // namespace semap::simulate
