#include "xacro.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>
#include <sstream>

#include "semap/common/error.hpp"

namespace semap::simulate {
namespace fs = std::filesystem;
using Scope = std::map<std::string, std::string>;

namespace {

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

std::string strip_namespace(const char* name) {
  const std::string n = name;
  return n.rfind("xacro:", 0) == 0 ? n.substr(6) : n;
}

// A macro parameter as params="" declares it: name, name:=default, name:=^ (the caller's value),
// name:=^|default, *name (the call's next element) or **name (that element's content).
struct Param {
  std::string name;
  int stars = 0;
  std::optional<std::string> fallback;
  bool from_caller = false;
};

Param parse_param(const std::string& word) {
  Param p;
  p.name = word;
  while (p.stars < 2 && p.name.size() > 1 && p.name.front() == '*') p.name.erase(0, 1), ++p.stars;
  if (const auto at = p.name.find(":="); at != std::string::npos) {
    std::string value = p.name.substr(at + 2);
    p.name.resize(at);
    if (!value.empty() && value.front() == '^') {
      p.from_caller = true;
      value.erase(0, 1);
      if (!value.empty() && value.front() == '|') p.fallback = value.substr(1);
    } else {
      p.fallback = value;
    }
  }
  return p;
}

struct Macro {
  std::vector<Param> params;
  const tinyxml2::XMLElement* body = nullptr;  // in a document of its own
  std::size_t elements = 0;                    // in its body: what one call adds
};

// What names mean where an element is evaluated: properties (text) and blocks (an element whose
// children are what <insert_block> inserts). A macro's frame starts as a copy of its caller's,
// as xacro's scopes see the caller's names.
struct Frame {
  Scope properties;
  std::map<std::string, const tinyxml2::XMLElement*> blocks;
  Frame* parent = nullptr;
};

class Expander {
 public:
  explicit Expander(const std::map<std::string, fs::path>& packages) : packages_(packages) {}

  XacroResult run(const fs::path& file) {
    root_doc_ = load(file);
    tinyxml2::XMLElement* robot = root_doc_->RootElement();
    produced_ = count_elements(robot);
    Frame global;
    substitute_attributes(robot, global, file);
    process(robot, global, file, 0);
    tinyxml2::XMLPrinter printer;
    root_doc_->Print(&printer);
    XacroResult result;
    result.urdf = printer.CStr();
    result.warnings = warnings_;
    return result;
  }

 private:
  [[noreturn]] static void fail(const fs::path& file, const tinyxml2::XMLElement* e, const std::string& why) {
    throw InputError(file.string(), "line " + std::to_string(e->GetLineNum()) + ": " + why);
  }
  void warn(const std::string& warning) {
    if (std::find(warnings_.begin(), warnings_.end(), warning) == warnings_.end()) warnings_.push_back(warning);
  }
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

  // ---- Text: $(...) substitution arguments and ${...} expressions, left to right ----

  std::string substitution_argument(const std::string& body, const fs::path& file) const {
    const auto space = body.find(' ');
    const std::string command = body.substr(0, space);
    std::string rest = space == std::string::npos ? "" : body.substr(space + 1);
    rest.erase(0, rest.find_first_not_of(' '));
    if (command == "find") return find_package(rest, file).string();
    if (command == "dirname") return fs::absolute(file).parent_path().string();
    if (command == "arg") {
      if (const auto it = args_.find(rest); it != args_.end()) return it->second;
      throw InputError(file.string(),
                       "$(arg " + rest + "): no <xacro:arg> gives it a default (semap passes no arguments)");
    }
    if (command == "env" || command == "optenv") {
      const auto name_end = rest.find(' ');
      const std::string name = rest.substr(0, name_end);
      if (const char* value = std::getenv(name.c_str())) return value;
      if (command == "optenv") return name_end == std::string::npos ? "" : rest.substr(name_end + 1);
      throw InputError(file.string(), "$(env " + name + "): the environment has no " + name);
    }
    throw InputError(file.string(), "$(" + body + "): semap's xacro has find, arg, env, optenv and dirname");
  }

  std::string substitute(const std::string& text, const Frame& frame, const fs::path& file) {
    std::string out;
    for (std::size_t pos = 0; pos < text.size();) {
      const auto at = text.find('$', pos);
      if (at == std::string::npos || at + 1 >= text.size()) {
        out += text.substr(pos);
        break;
      }
      out += text.substr(pos, at - pos);
      if (out.size() > kMaxText) throw InputError(file.string(), "a property or attribute grows past 1 MiB of text (properties that repeat each other)");
      const char kind = text[at + 1];
      if (kind == '$' && at + 2 < text.size() &&
          (text[at + 2] == '{' || text[at + 2] == '(')) {  // $${ and $$( are literal
        out += text.substr(at + 1, 2);
        pos = at + 3;
      } else if (kind == '{') {
        // The closing brace is the first '}' (expressions hold no braces).
        const auto end = text.find('}', at);
        if (end == std::string::npos) throw InputError(file.string(), "unterminated ${ in '" + text + "'");
        const std::string body = text.substr(at + 2, end - at - 2);
        int unbalanced = 0;
        try {
          out += evaluate_expression(body, frame.properties, unbalanced);
        } catch (const InputError& e) {
          throw InputError(file.string(), e.problem());
        }
        if (unbalanced) warn(file.string() + ": ${" + body + "} has an unbalanced ')', ignored");
        pos = end + 1;
      } else if (kind == '(') {
        std::size_t end = at + 2;
        for (int depth = 1; end < text.size() && depth > 0; ++end)
          depth += text[end] == '(' ? 1 : text[end] == ')' ? -1 : 0;
        if (end > text.size() || text[end - 1] != ')')
          throw InputError(file.string(), "unterminated $( in '" + text + "'");
        out += substitution_argument(text.substr(at + 2, end - at - 3), file);
        pos = end;
      } else {
        out += '$';
        pos = at + 1;
      }
    }
    if (out.size() > kMaxText) throw InputError(file.string(), "a property or attribute grows past 1 MiB of text (properties that repeat each other)");
    return out;
  }

  void substitute_attributes(tinyxml2::XMLElement* e, const Frame& frame, const fs::path& file) {
    for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next())
      if (std::string(a->Value()).find('$') != std::string::npos)
        e->SetAttribute(a->Name(), substitute(a->Value(), frame, file).c_str());
  }

  std::string attribute(const tinyxml2::XMLElement* e, const char* name, const Frame& frame, const fs::path& file) {
    const char* value = e->Attribute(name);
    return value ? substitute(value, frame, file) : std::string();
  }

  // ---- Elements, in document order as xacro evaluates them ----

  // A new element, not in the tree, holding copies of `from`'s children (or of `from` itself).
  tinyxml2::XMLElement* holder_of(const tinyxml2::XMLElement* from, bool itself = false) {
    tinyxml2::XMLElement* holder = root_doc_->NewElement("expansion");
    if (itself)
      holder->InsertEndChild(from->DeepClone(root_doc_.get()));
    else
      for (const tinyxml2::XMLNode* c = from->FirstChild(); c; c = c->NextSibling())
        holder->InsertEndChild(c->DeepClone(root_doc_.get()));
    return holder;
  }
  // A copy kept for later (a block): in a document of its own, alive for the whole run.
  const tinyxml2::XMLElement* keep(const tinyxml2::XMLElement* holder) {
    auto doc = std::make_unique<tinyxml2::XMLDocument>();
    doc->InsertEndChild(holder->DeepClone(doc.get()));
    kept_.push_back(std::move(doc));
    return kept_.back()->RootElement();
  }
  // Puts `holder`'s children where `e` is and removes `e` (and the holder).
  void splice(tinyxml2::XMLElement* parent, tinyxml2::XMLElement* e, tinyxml2::XMLElement* holder) {
    tinyxml2::XMLNode* after = e;
    while (tinyxml2::XMLNode* c = holder->FirstChild()) after = parent->InsertAfterChild(after, c);
    root_doc_->DeleteNode(holder);
    parent->DeleteChild(e);
  }

  void process(tinyxml2::XMLElement* parent, Frame& frame, const fs::path& file, int depth) {
    if (depth > 100) throw InputError(file.string(), "macros or includes nested deeper than 100 (recursion?)");
    for (tinyxml2::XMLElement* e = parent->FirstChildElement(); e;) {
      tinyxml2::XMLElement* next = e->NextSiblingElement();
      const std::string tag = strip_namespace(e->Name());
      const bool namespaced = tag.size() != std::string(e->Name()).size();
      if (tag == "include")
        include(parent, e, frame, file, depth);
      else if (tag == "property")
        define_property(parent, e, frame, file);
      else if (tag == "macro")
        define_macro(parent, e, file);
      else if (namespaced && tag == "arg")
        define_arg(parent, e, frame, file);
      else if (namespaced && (tag == "if" || tag == "unless"))
        conditional(parent, e, tag == "if", frame, file, depth);
      else if (namespaced && tag == "insert_block")
        insert_block(parent, e, frame, file, depth);
      else if (macros_.count(tag))
        call(parent, e, macros_.at(tag), frame, file, depth);
      else if (namespaced) {
        warn(file.string() + ": line " + std::to_string(e->GetLineNum()) + ": <" + e->Name() +
             "> is not supported and was left out");
        parent->DeleteChild(e);
      } else {
        substitute_attributes(e, frame, file);
        for (tinyxml2::XMLNode* c = e->FirstChild(); c; c = c->NextSibling())
          if (tinyxml2::XMLText* t = c->ToText(); t && std::string(t->Value()).find('$') != std::string::npos)
            t->SetValue(substitute(t->Value(), frame, file).c_str());
        process(e, frame, file, depth);
      }
      e = next;
    }
  }

  void include(tinyxml2::XMLElement* parent, tinyxml2::XMLElement* e, Frame& frame, const fs::path& file, int depth) {
    const std::string name = attribute(e, "filename", frame, file);
    if (name.empty()) fail(file, e, "<include> without filename");
    fs::path included = name;
    if (included.is_relative()) included = file.parent_path() / included;
    if (!fs::exists(included)) fail(file, e, "includes " + included.string() + ", which is not there");
    const auto doc = load(included);
    produce(count_elements(doc->RootElement()), file);
    tinyxml2::XMLElement* holder = holder_of(doc->RootElement());
    process(holder, frame, included, depth + 1);  // an included file's definitions are the includer's
    splice(parent, e, holder);
  }

  void define_property(tinyxml2::XMLElement* parent, tinyxml2::XMLElement* e, Frame& frame, const fs::path& file) {
    const char* name = e->Attribute("name");
    if (!name) fail(file, e, "<property> without name");
    const char* where = e->Attribute("scope");
    auto set = [&](auto&& assign) {
      assign(frame);
      if (where && std::string(where) == "parent" && frame.parent) assign(*frame.parent);
      if (where && std::string(where) == "global")
        for (Frame* f = frame.parent; f; f = f->parent) assign(*f);
    };
    if (e->Attribute("value")) {
      const std::string value = attribute(e, "value", frame, file);
      set([&](Frame& f) { f.properties[name] = value; });
    } else if (e->Attribute("default")) {
      const std::string value = attribute(e, "default", frame, file);
      set([&](Frame& f) { f.properties.try_emplace(name, value); });
    } else if (e->FirstChildElement()) {
      const tinyxml2::XMLElement* block = keep(holder_of(e));
      set([&](Frame& f) { f.blocks[name] = block; });
    } else {
      fail(file, e, "<property> needs name and value");
    }
    parent->DeleteChild(e);
  }

  void define_macro(tinyxml2::XMLElement* parent, tinyxml2::XMLElement* e, const fs::path& file) {
    const char* name = e->Attribute("name");
    if (!name) fail(file, e, "<macro> without name");
    Macro m;
    std::istringstream words(e->Attribute("params") ? e->Attribute("params") : "");
    for (std::string word; words >> word;) m.params.push_back(parse_param(word));
    m.body = keep(e);
    m.elements = count_elements(m.body);
    macros_[strip_namespace(name)] = std::move(m);
    parent->DeleteChild(e);
  }

  void define_arg(tinyxml2::XMLElement* parent, tinyxml2::XMLElement* e, Frame& frame, const fs::path& file) {
    const char* name = e->Attribute("name");
    if (!name) fail(file, e, "<xacro:arg> without name");
    if (e->Attribute("default")) args_.try_emplace(name, attribute(e, "default", frame, file));
    parent->DeleteChild(e);
  }

  void conditional(tinyxml2::XMLElement* parent, tinyxml2::XMLElement* e, bool when, Frame& frame, const fs::path& file,
                   int depth) {
    const std::string value = attribute(e, "value", frame, file);
    const auto condition = xacro_condition(value);
    if (!condition)
      fail(file, e,
           std::string("<xacro:") + (when ? "if" : "unless") + "> value '" + value + "' is neither true nor false");
    if (*condition != when) {
      parent->DeleteChild(e);
      return;
    }
    tinyxml2::XMLElement* holder = holder_of(e);
    process(holder, frame, file, depth + 1);
    splice(parent, e, holder);
  }

  void insert_block(tinyxml2::XMLElement* parent, tinyxml2::XMLElement* e, Frame& frame, const fs::path& file,
                    int depth) {
    const std::string name = attribute(e, "name", frame, file);
    const auto block = frame.blocks.find(name);
    if (block == frame.blocks.end()) fail(file, e, "<xacro:insert_block name=\"" + name + "\">: no such block");
    produce(count_elements(block->second), file);
    tinyxml2::XMLElement* holder = holder_of(block->second);
    process(holder, frame, file, depth + 1);
    splice(parent, e, holder);
  }

  void call(tinyxml2::XMLElement* parent, tinyxml2::XMLElement* e, const Macro& m, Frame& caller, const fs::path& file,
            int depth) {
    Frame inner{caller.properties, caller.blocks, &caller};
    // The call's content is evaluated where the call is; its elements are the block parameters.
    tinyxml2::XMLElement* content = holder_of(e);
    process(content, caller, file, depth + 1);
    const tinyxml2::XMLElement* block = content->FirstChildElement();
    const std::string macro = strip_namespace(e->Name());
    for (const auto& param : m.params) {
      if (param.stars) {
        if (!block)
          fail(file, e,
               "macro " + macro + " needs a block for " + std::string(std::size_t(param.stars), '*') + param.name);
        inner.blocks[param.name] = keep(param.stars == 1 ? holder_of(block, true) : holder_of(block));
        block = block->NextSiblingElement();
      } else if (const char* value = e->Attribute(param.name.c_str())) {
        inner.properties[param.name] = substitute(value, caller, file);
      } else if (param.from_caller && caller.properties.count(param.name)) {
        inner.properties[param.name] = caller.properties.at(param.name);
      } else if (param.fallback) {
        inner.properties[param.name] = substitute(*param.fallback, caller, file);
      } else {
        fail(file, e, "macro " + macro + " needs parameter " + param.name);
      }
    }
    root_doc_->DeleteNode(content);
    produce(m.elements, file);
    tinyxml2::XMLElement* holder = holder_of(m.body);
    process(holder, inner, file, depth + 1);
    splice(parent, e, holder);
  }

  const std::map<std::string, fs::path>& packages_;
  std::unique_ptr<tinyxml2::XMLDocument> root_doc_;
  std::vector<std::unique_ptr<tinyxml2::XMLDocument>> kept_;
  std::map<std::string, Macro> macros_;
  std::map<std::string, std::string> args_;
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

XacroResult expand_xacro(const fs::path& file, const std::map<std::string, fs::path>& packages) {
  Expander expander(packages);
  return expander.run(file);
}

}  // namespace semap::simulate
