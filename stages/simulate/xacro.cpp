#include "xacro.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>

#include "semap/common/error.hpp"

namespace semap::simulate {
namespace fs = std::filesystem;
using Scope = std::map<std::string, std::string>;

namespace {

// Recursive-descent arithmetic: expression = term {(+|-) term}; term = factor {(*|/) factor};
// factor = [-|+] (number | name | '(' expression ')').
class Parser {
 public:
  Parser(const std::string& text, const Scope& scope, int& unbalanced) : text_(text), scope_(scope), unbalanced_(unbalanced) {}
  double parse() {
    double v = expression();
    skip();
    while (pos_ < text_.size() && text_[pos_] == ')') {  // the model's stray ')'
      ++unbalanced_;
      ++pos_;
      skip();
    }
    if (pos_ != text_.size()) fail("unexpected '" + text_.substr(pos_, 1) + "'");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const { throw InputError("", "expression ${" + text_ + "}: " + why); }
  void skip() { while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_; }
  double expression() {
    double v = term();
    while (true) {
      skip();
      if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) {
        const char op = text_[pos_++];
        const double rhs = term();
        v = op == '+' ? v + rhs : v - rhs;
      } else {
        return v;
      }
    }
  }
  double term() {
    double v = factor();
    while (true) {
      skip();
      if (pos_ < text_.size() && (text_[pos_] == '*' || text_[pos_] == '/')) {
        const char op = text_[pos_++];
        const double rhs = factor();
        if (op == '/' && rhs == 0) fail("division by zero");
        v = op == '*' ? v * rhs : v / rhs;
      } else {
        return v;
      }
    }
  }
  double factor() {
    skip();
    if (pos_ >= text_.size()) fail("ends too early");
    const char c = text_[pos_];
    if (c == '-' || c == '+') {
      ++pos_;
      const double v = factor();
      return c == '-' ? -v : v;
    }
    if (c == '(') {
      ++pos_;
      const double v = expression();
      skip();
      if (pos_ >= text_.size() || text_[pos_] != ')') fail("missing ')'");
      ++pos_;
      return v;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      double v = 0;
      const auto r = std::from_chars(text_.data() + pos_, text_.data() + text_.size(), v);
      if (r.ec != std::errc()) fail("bad number");
      pos_ = std::size_t(r.ptr - text_.data());
      return v;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const std::size_t start = pos_;
      while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_')) ++pos_;
      const std::string name = text_.substr(start, pos_ - start);
      const auto it = scope_.find(name);
      if (it == scope_.end()) fail("unknown property '" + name + "'");
      double v = 0;
      const std::string& s = it->second;
      const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size()) fail("property '" + name + "' = '" + s + "' is not a number");
      return v;
    }
    fail("unexpected '" + std::string(1, c) + "'");
  }

  const std::string& text_;
  const Scope& scope_;
  int& unbalanced_;
  std::size_t pos_ = 0;
};

std::string format_number(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

std::string strip_namespace(const char* name) {
  const std::string n = name;
  return n.rfind("xacro:", 0) == 0 ? n.substr(6) : n;
}

struct Macro {
  std::vector<std::string> params;
  const tinyxml2::XMLElement* body = nullptr;
  std::size_t elements = 0;  // in its body: what one call adds
};

// The expansion's budget: macros or includes that call each other twice per level double the
// tree at every level (and properties holding two copies of the one before, the text), so a
// few lines would fill the machine. The IAS kitchen expands to about 2 000 elements; a whole
// building's model stays well under a million.
constexpr std::size_t kMaxElements = 1000000;
constexpr std::size_t kMaxText = std::size_t(1) << 20;  // one attribute or property value

std::size_t count_elements(const tinyxml2::XMLNode* node) {
  std::size_t n = node->ToElement() ? 1 : 0;
  for (const tinyxml2::XMLNode* c = node->FirstChild(); c; c = c->NextSibling()) n += count_elements(c);
  return n;
}

class Expander {
 public:
  Expander(const std::map<std::string, fs::path>& packages) : packages_(packages) {}

  XacroResult run(const fs::path& file) {
    root_doc_ = load(file);
    tinyxml2::XMLElement* robot = root_doc_->RootElement();
    produced_ = count_elements(robot);
    inline_includes(robot, file, 0);
    collect(robot, file);
    expand_children(robot, global_, file, 0);
    tinyxml2::XMLPrinter printer;
    root_doc_->Print(&printer);
    XacroResult result;
    result.urdf = printer.CStr();
    result.warnings = warnings_;
    return result;
  }

 private:
  void produce(std::size_t elements, const fs::path& file) {
    produced_ += elements;
    if (produced_ > kMaxElements)
      throw InputError(file.string(), "expands to more than " + std::to_string(kMaxElements) +
                                          " elements (macros or includes that multiply each other); refused before it fills the memory");
  }

  std::unique_ptr<tinyxml2::XMLDocument> load(const fs::path& file) {
    auto doc = std::make_unique<tinyxml2::XMLDocument>();
    if (!fs::is_regular_file(file)) throw InputError(file.string(), "file not found");
    if (doc->LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS)
      throw InputError(file.string(), std::string("not well-formed XML: ") + (doc->ErrorStr() ? doc->ErrorStr() : "?"));
    if (!doc->RootElement()) throw InputError(file.string(), "no root element");
    return doc;
  }

  fs::path find_package(const std::string& name, const fs::path& from) const {
    if (const auto it = packages_.find(name); it != packages_.end()) return it->second;
    if (const auto found = find_ros_package(name, from)) return *found;
    throw InputError(from.string(), "$(find " + name + "): package not found on ROS_PACKAGE_PATH or above the file");
  }

  std::string resolve_finds(const std::string& text, const fs::path& from) const {
    std::string out = text;
    for (std::size_t at; (at = out.find("$(find ")) != std::string::npos;) {
      const auto end = out.find(')', at);
      if (end == std::string::npos) throw InputError(from.string(), "unterminated $(find ...)");
      const std::string pkg = out.substr(at + 7, end - at - 7);
      out.replace(at, end - at + 1, find_package(pkg, from).string());
    }
    return out;
  }

  // Replaces every <include> by the children of the included file's root, recursively.
  void inline_includes(tinyxml2::XMLElement* parent, const fs::path& file, int depth) {
    if (depth > 50) throw InputError(file.string(), "includes nested deeper than 50 (a cycle?)");
    for (tinyxml2::XMLElement* e = parent->FirstChildElement(); e;) {
      tinyxml2::XMLElement* next = e->NextSiblingElement();
      if (strip_namespace(e->Name()) == "include") {
        const char* name = e->Attribute("filename");
        if (!name) throw InputError(file.string(), "line " + std::to_string(e->GetLineNum()) + ": <include> without filename");
        fs::path included = resolve_finds(name, file);
        if (included.is_relative()) included = file.parent_path() / included;
        if (!fs::exists(included))
          throw InputError(file.string(), "line " + std::to_string(e->GetLineNum()) + ": includes " + included.string() + ", which is not there");
        auto doc = load(included);
        tinyxml2::XMLElement* root = doc->RootElement();
        inline_includes(root, included, depth + 1);
        produce(count_elements(root), file);
        tinyxml2::XMLNode* after = e;
        for (const tinyxml2::XMLNode* child = root->FirstChild(); child; child = child->NextSibling())
          after = parent->InsertAfterChild(after, child->DeepClone(parent->GetDocument()));  // same document as the parent
        parent->DeleteChild(e);
      }
      e = next;
    }
  }

  // Global properties and macros, removed from the tree (later definitions win, as in xacro).
  void collect(tinyxml2::XMLElement* parent, const fs::path& file) {
    for (tinyxml2::XMLElement* e = parent->FirstChildElement(); e;) {
      tinyxml2::XMLElement* next = e->NextSiblingElement();
      const std::string kind = strip_namespace(e->Name());
      if (kind == "property") {
        const char* name = e->Attribute("name");
        const char* value = e->Attribute("value");
        if (!name || !value) throw InputError(file.string(), "line " + std::to_string(e->GetLineNum()) + ": <property> needs name and value");
        global_[name] = substitute(value, global_, file);
        parent->DeleteChild(e);
      } else if (kind == "macro") {
        const char* name = e->Attribute("name");
        if (!name) throw InputError(file.string(), "line " + std::to_string(e->GetLineNum()) + ": <macro> without name");
        Macro m;
        if (const char* params = e->Attribute("params")) {
          std::string p = params;
          for (std::size_t start = 0; start < p.size();) {
            while (start < p.size() && std::isspace(static_cast<unsigned char>(p[start]))) ++start;
            std::size_t end = start;
            while (end < p.size() && !std::isspace(static_cast<unsigned char>(p[end]))) ++end;
            if (end > start) m.params.push_back(p.substr(start, end - start));
            start = end;
          }
        }
        // Keep the body alive in a document of its own once it leaves the tree.
        auto holder = std::make_unique<tinyxml2::XMLDocument>();
        holder->InsertEndChild(e->DeepClone(holder.get()));
        m.body = holder->RootElement();
        m.elements = count_elements(m.body);
        macro_docs_.push_back(std::move(holder));
        macros_[name] = m;
        parent->DeleteChild(e);
      }
      e = next;
    }
  }

  std::string substitute(const std::string& text, const Scope& scope, const fs::path& file) {
    std::string out;
    for (std::size_t pos = 0; pos < text.size();) {
      const auto at = text.find("${", pos);
      if (at == std::string::npos) {
        out += text.substr(pos);
        break;
      }
      out += text.substr(pos, at - pos);
      if (out.size() > kMaxText) throw InputError(file.string(), "a property or attribute grows past 1 MiB of text (properties that repeat each other)");
      // The closing brace is the first '}' (expressions hold no braces).
      const auto end = text.find('}', at);
      if (end == std::string::npos) throw InputError(file.string(), "unterminated ${ in '" + text + "'");
      const std::string body = text.substr(at + 2, end - at - 2);
      int unbalanced = 0;
      try {
        out += evaluate_expression(body, scope, unbalanced);
      } catch (const InputError& e) {
        throw InputError(file.string(), e.problem());
      }
      if (unbalanced) {
        const std::string warning = file.string() + ": ${" + body + "} has an unbalanced ')', ignored";
        if (std::find(warnings_.begin(), warnings_.end(), warning) == warnings_.end()) warnings_.push_back(warning);
      }
      pos = end + 1;
    }
    if (out.size() > kMaxText) throw InputError(file.string(), "a property or attribute grows past 1 MiB of text (properties that repeat each other)");
    return resolve_finds(out, file);
  }

  void substitute_attributes(tinyxml2::XMLElement* e, const Scope& scope, const fs::path& file) {
    for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
      const std::string value = a->Value();
      if (value.find("${") != std::string::npos || value.find("$(find") != std::string::npos)
        e->SetAttribute(a->Name(), substitute(value, scope, file).c_str());
    }
  }

  // Expands macro calls and expressions among `parent`'s children with `scope`.
  void expand_children(tinyxml2::XMLElement* parent, const Scope& scope, const fs::path& file, int depth) {
    if (depth > 100) throw InputError(file.string(), "macros nested deeper than 100 (recursion?)");
    for (tinyxml2::XMLElement* e = parent->FirstChildElement(); e;) {
      tinyxml2::XMLElement* next = e->NextSiblingElement();
      const auto macro = macros_.find(strip_namespace(e->Name()));
      if (macro == macros_.end()) {
        substitute_attributes(e, scope, file);
        expand_children(e, scope, file, depth);
        e = next;
        continue;
      }
      Scope inner = global_;
      for (const auto& param : macro->second.params) {
        const char* value = e->Attribute(param.c_str());
        if (!value)
          throw InputError(file.string(), "line " + std::to_string(e->GetLineNum()) + ": macro " + macro->first + " needs parameter " + param);
        inner[param] = substitute(value, scope, file);
      }
      // The body's children replace the call, expanded in the macro's own scope.
      produce(macro->second.elements, file);
      tinyxml2::XMLElement* holder = root_doc_->NewElement("expansion");
      for (const tinyxml2::XMLNode* child = macro->second.body->FirstChild(); child; child = child->NextSibling())
        if (child->ToElement()) holder->InsertEndChild(child->DeepClone(root_doc_.get()));
      expand_children(holder, inner, file, depth + 1);
      tinyxml2::XMLNode* after = e;
      while (tinyxml2::XMLElement* c = holder->FirstChildElement()) after = parent->InsertAfterChild(after, c);
      root_doc_->DeleteNode(holder);
      parent->DeleteChild(e);
      e = next;
    }
  }

  std::map<std::string, fs::path> packages_;
  std::unique_ptr<tinyxml2::XMLDocument> root_doc_;
  std::vector<std::unique_ptr<tinyxml2::XMLDocument>> macro_docs_;
  std::map<std::string, Macro> macros_;
  Scope global_;
  std::vector<std::string> warnings_;
  std::size_t produced_ = 0;  // elements in the tree and added by expansion so far
};

}  // namespace

namespace {

// The <name> a package.xml declares, or "".
std::string package_name(const fs::path& manifest) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(manifest.c_str()) != tinyxml2::XML_SUCCESS || !doc.RootElement()) return "";
  const tinyxml2::XMLElement* n = doc.RootElement()->FirstChildElement("name");
  return n && n->GetText() ? std::string(n->GetText()) : "";
}

std::optional<fs::path> find_below(const fs::path& root, const std::string& name, int depth) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return std::nullopt;
  // A folder with a package.xml is a package, named by it; as rospack, nothing inside it is searched.
  const fs::path manifest = root / "package.xml";
  if (fs::is_regular_file(manifest, ec)) return package_name(manifest) == name ? std::optional<fs::path>(root) : std::nullopt;
  if (root.filename() == name) return root;
  if (depth == 0) return std::nullopt;
  std::vector<fs::path> children;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (e.is_directory(ec) && e.path().filename().string().front() != '.') children.push_back(e.path());
  std::sort(children.begin(), children.end());  // the same package whatever the file system's order
  for (const auto& child : children)
    if (const auto found = find_below(child, name, depth - 1)) return found;
  return std::nullopt;
}

}  // namespace

std::optional<fs::path> find_ros_package(const std::string& name, const fs::path& from) {
  if (const char* path = std::getenv("ROS_PACKAGE_PATH")) {
    const std::string roots = path;
    for (std::size_t start = 0; start <= roots.size();) {
      const std::size_t end = std::min(roots.find(':', start), roots.size());
      if (end > start)
        if (const auto found = find_below(roots.substr(start, end - start), name, 4)) return found;
      start = end + 1;
    }
  }
  for (fs::path dir = fs::absolute(from).parent_path(); !dir.empty(); dir = dir.parent_path()) {
    if (dir.filename() == name) return dir;
    if (dir == dir.root_path()) break;
  }
  return std::nullopt;
}

std::string evaluate_expression(const std::string& expression, const Scope& scope, int& unbalanced) {
  // A lone name is substituted as text: "${rpy}" may be "0 0 1.57".
  std::string trimmed = expression;
  trimmed.erase(0, trimmed.find_first_not_of(" \t"));
  trimmed.erase(trimmed.find_last_not_of(" \t") + 1);
  if (const auto it = scope.find(trimmed); it != scope.end()) return it->second;
  Parser parser(expression, scope, unbalanced);
  return format_number(parser.parse());
}

XacroResult expand_xacro(const fs::path& file, const std::map<std::string, fs::path>& packages) {
  Expander expander(packages);
  return expander.run(file);
}

}  // namespace semap::simulate
