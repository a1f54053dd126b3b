#include "rrr/core/options.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {

std::string JoinChoices(const std::vector<std::string>& choices) {
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  return list;
}

namespace {

std::string JoinPath(const std::vector<std::string>& path, const std::string& leaf) {
  std::string name;
  for (const auto& part : path) name += part + ".";
  return name + leaf;
}

std::string Describe(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "null";
}

// Converts one YAML node to a field value, or throws an InputError naming the key.
template <typename T>
T Convert(const YAML::Node& node, const std::string& source, const std::string& key, const char* expected) {
  if (!node.IsScalar()) {
    throw InputError(source, key, "wrong type: got " + Describe(node), expected);
  }
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(source, key, "wrong type: got " + Describe(node), expected);
  }
}

template <typename T>
std::vector<T> ConvertList(const YAML::Node& node, const std::string& source, const std::string& key,
                           const char* expected) {
  if (!node.IsSequence()) {
    throw InputError(source, key, "wrong type: got " + Describe(node), expected);
  }
  std::vector<T> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    values.push_back(Convert<T>(node[i], source, key + "[" + std::to_string(i) + "]", expected));
  }
  return values;
}

int64_t ConvertInt(const YAML::Node& node, const std::string& source, const std::string& key, int64_t lo, int64_t hi,
                   const char* expected) {
  const auto value = Convert<long long>(node, source, key, expected);
  if (value < lo || value > hi) {
    throw InputError(source, key, "value " + node.Scalar() + " out of range", expected);
  }
  return value;
}

// An InputError of `source` at `key` unless `value` is one of `allowed`.
void RequireChoice(const std::string& source, const std::string& key, const std::string& value,
                   const std::vector<std::string>& allowed) {
  for (const auto& a : allowed) {
    if (a == value) return;
  }
  throw InputError(source, key, "unknown value '" + value + "'", "one of: " + JoinChoices(allowed));
}

// Applies a YAML mapping to the visited fields; rejects keys no field or section declares.
class YamlApplier : public OptionVisitor {
 public:
  YamlApplier(const YAML::Node& root, std::string source) : source_(std::move(source)) {
    frames_.push_back({root, {}});
  }

  void Finish() { CheckUnknown(frames_.back()); }

  void Field(const char* name, bool& value, const char* doc) override {
    if (auto n = Lookup(name); n.IsDefined()) value = Convert<bool>(n, source_, Key(name), "true or false");
  }
  void Field(const char* name, int& value, const char* doc) override {
    if (auto n = Lookup(name); n.IsDefined()) {
      value = static_cast<int>(ConvertInt(n, source_, Key(name), INT32_MIN, INT32_MAX, "an integer"));
    }
  }
  void Field(const char* name, int64_t& value, const char* doc) override {
    if (auto n = Lookup(name); n.IsDefined())
      value = ConvertInt(n, source_, Key(name), INT64_MIN, INT64_MAX, "an integer");
  }
  void Field(const char* name, double& value, const char* doc) override {
    if (auto n = Lookup(name); n.IsDefined()) value = Convert<double>(n, source_, Key(name), "a number");
  }
  void Field(const char* name, std::string& value, const char* doc) override {
    if (auto n = Lookup(name); n.IsDefined()) value = Convert<std::string>(n, source_, Key(name), "a string");
  }
  void Field(const char* name, std::vector<int>& value, const char* doc) override {
    if (auto n = Lookup(name); n.IsDefined()) value = ConvertList<int>(n, source_, Key(name), "a list of integers");
  }
  void Field(const char* name, std::vector<double>& value, const char* doc) override {
    if (auto n = Lookup(name); n.IsDefined()) value = ConvertList<double>(n, source_, Key(name), "a list of numbers");
  }
  void Field(const char* name, std::vector<std::string>& value, const char* doc) override {
    if (auto n = Lookup(name); n.IsDefined())
      value = ConvertList<std::string>(n, source_, Key(name), "a list of strings");
  }
  void Choice(const char* name, std::string& value, const std::vector<std::string>& allowed, const char* doc) override {
    if (auto n = Lookup(name); n.IsDefined()) {
      value = Convert<std::string>(n, source_, Key(name), ("one of: " + JoinChoices(allowed)).c_str());
      RequireChoice(source_, Key(name), value, allowed);
    }
  }

 protected:
  void BeginSection(const char* name, const char* doc) override {
    YAML::Node child = Lookup(name);
    if (child.IsDefined() && !child.IsMap()) {
      throw InputError(source_, Key(name), "wrong type: got " + Describe(child), "a mapping");
    }
    path_.push_back(name);
    frames_.push_back({child, {}});
  }
  void EndSection() override {
    CheckUnknown(frames_.back());
    frames_.pop_back();
    path_.pop_back();
  }
  int BeginList(const char* name, int current_size, const char* doc) override {
    const YAML::Node list = Lookup(name);
    lists_.push_back(list);
    if (!list.IsDefined()) return -1;
    if (!list.IsSequence()) {
      throw InputError(source_, Key(name), "wrong type: got " + Describe(list), "a list of mappings");
    }
    return static_cast<int>(list.size());
  }
  void BeginListItem(const char* item_name, int index) override {
    const YAML::Node& list = lists_.back();
    YAML::Node item = list.IsDefined() ? list[static_cast<std::size_t>(index)] : YAML::Node(YAML::NodeType::Undefined);
    if (item.IsDefined() && !item.IsMap()) {
      throw InputError(source_, Key(item_name), "wrong type: got " + Describe(item), "a mapping");
    }
    path_.push_back(item_name);
    frames_.push_back({item, {}});
  }
  void EndList() override { lists_.pop_back(); }

 private:
  struct Frame {
    YAML::Node node;
    std::set<std::string> known;
  };

  std::string Key(const char* name) const { return JoinPath(path_, name); }

  // The node for `name` in the current mapping, or an undefined node when the key is absent
  // or null. Const access: yaml-cpp's non-const operator[] would insert the key.
  YAML::Node Lookup(const char* name) {
    Frame& frame = frames_.back();
    frame.known.insert(name);
    const YAML::Node& mapping = frame.node;
    if (!mapping.IsDefined() || !mapping.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node child = mapping[name];
    if (!child.IsDefined() || child.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
    return child;
  }

  void CheckUnknown(const Frame& frame) const {
    if (!frame.node.IsDefined() || !frame.node.IsMap()) return;
    for (const auto& entry : frame.node) {
      // A YAML key may itself be a mapping or a list ("? {a: 1}\n: 2"); option names are plain words
      // (found by tests/fuzz/options_fuzzer: as<std::string>() threw yaml-cpp's exception).
      if (!entry.first.IsScalar()) {
        throw InputError(source_, JoinPath(path_, "?"), "a key that is " + Describe(entry.first),
                         "option names as plain keys");
      }
      const std::string key = entry.first.as<std::string>();
      if (frame.known.count(key) == 0) {
        std::string known;
        for (const auto& k : frame.known) known += (known.empty() ? "" : ", ") + k;
        throw InputError(source_, JoinPath(path_, key), "unknown key", "one of: " + known);
      }
    }
  }

  std::string source_;
  std::vector<std::string> path_;
  std::vector<Frame> frames_;
  std::vector<YAML::Node> lists_;
};

// Finds the field with a dotted name and sets it from a YAML-parsed value.
// A visitor that only reads the fields: it knows each field's dotted name and leaves lists as they are.
class PathVisitor : public OptionVisitor {
 protected:
  void BeginSection(const char* name, const char* doc) override { path_.push_back(name); }
  void EndSection() override { path_.pop_back(); }
  int BeginList(const char* name, int current_size, const char* doc) override { return -1; }
  void BeginListItem(const char* item_name, int index) override { path_.push_back(item_name); }
  void EndList() override {}
  std::string DottedName(const char* name) const { return JoinPath(path_, name); }

 private:
  std::vector<std::string> path_;
};

class DottedSetter : public PathVisitor {
 public:
  DottedSetter(std::string target, YAML::Node value, std::string source)
      : target_(std::move(target)), value_(std::move(value)), source_(std::move(source)) {}
  bool found() const { return found_; }
  const std::vector<std::string>& names() const { return names_; }

  void Field(const char* name, bool& v, const char* d) override { Set(name, v, "true or false"); }
  void Field(const char* name, int& v, const char* d) override {
    if (Match(name)) v = static_cast<int>(ConvertInt(value_, source_, target_, INT32_MIN, INT32_MAX, "an integer"));
  }
  void Field(const char* name, int64_t& v, const char* d) override {
    if (Match(name)) v = ConvertInt(value_, source_, target_, INT64_MIN, INT64_MAX, "an integer");
  }
  void Field(const char* name, double& v, const char* d) override { Set(name, v, "a number"); }
  void Field(const char* name, std::string& v, const char* d) override { Set(name, v, "a string"); }
  void Field(const char* name, std::vector<int>& v, const char* d) override {
    if (Match(name)) v = ConvertList<int>(value_, source_, target_, "a list of integers, e.g. [1, 2]");
  }
  void Field(const char* name, std::vector<double>& v, const char* d) override {
    if (Match(name)) v = ConvertList<double>(value_, source_, target_, "a list of numbers, e.g. [0.5, 1]");
  }
  void Field(const char* name, std::vector<std::string>& v, const char* d) override {
    if (Match(name)) v = ConvertList<std::string>(value_, source_, target_, "a list of strings, e.g. [a, b]");
  }
  void Choice(const char* name, std::string& v, const std::vector<std::string>& allowed, const char* d) override {
    if (!Match(name)) return;
    v = Convert<std::string>(value_, source_, target_, ("one of: " + JoinChoices(allowed)).c_str());
    RequireChoice(source_, target_, v, allowed);
  }

 private:
  bool Match(const char* name) {
    const std::string full = DottedName(name);
    names_.push_back(full);
    if (full != target_) return false;
    found_ = true;
    return true;
  }
  template <typename T>
  void Set(const char* name, T& v, const char* expected) {
    if (Match(name)) v = Convert<T>(value_, source_, target_, expected);
  }

  std::string target_;
  YAML::Node value_;
  std::string source_;
  std::vector<std::string> names_;
  bool found_ = false;
};

// Lists every field with its type, YAML-formatted value and doc string.
class Lister : public PathVisitor {
 public:
  std::vector<OptionInfo> options;

  void Field(const char* n, bool& v, const char* d) override { Add(n, "bool", v ? "true" : "false", d); }
  void Field(const char* n, int& v, const char* d) override { Add(n, "int", std::to_string(v), d); }
  void Field(const char* n, int64_t& v, const char* d) override { Add(n, "int64", std::to_string(v), d); }
  void Field(const char* n, double& v, const char* d) override { Add(n, "double", Emit(v), d); }
  void Field(const char* n, std::string& v, const char* d) override { Add(n, "string", Emit(v), d); }
  void Field(const char* n, std::vector<int>& v, const char* d) override { Add(n, "[int]", Emit(v), d); }
  void Field(const char* n, std::vector<double>& v, const char* d) override { Add(n, "[double]", Emit(v), d); }
  void Field(const char* n, std::vector<std::string>& v, const char* d) override { Add(n, "[string]", Emit(v), d); }

 private:
  template <typename T>
  static std::string Emit(const T& value) {
    YAML::Emitter out;
    out << YAML::Flow << YAML::DoublePrecision(17) << value;
    return out.c_str();
  }
  void Add(const char* name, const char* type, std::string value, const char* doc) {
    options.push_back({DottedName(name), type, std::move(value), doc ? doc : ""});
  }
};

// Writes the visited options as a nested YAML mapping with the docs as comments.
class YamlWriter : public OptionVisitor {
 public:
  YamlWriter() {
    out_ << YAML::DoublePrecision(17);
    out_ << YAML::BeginMap;
  }
  std::string Finish() {
    out_ << YAML::EndMap;
    return std::string(out_.c_str()) + "\n";
  }

  void Field(const char* n, bool& v, const char* d) override { Put(n, v, d); }
  void Field(const char* n, int& v, const char* d) override { Put(n, v, d); }
  void Field(const char* n, int64_t& v, const char* d) override { Put(n, static_cast<long long>(v), d); }
  void Field(const char* n, double& v, const char* d) override { Put(n, v, d); }
  void Field(const char* n, std::string& v, const char* d) override { Put(n, v, d); }
  void Field(const char* n, std::vector<int>& v, const char* d) override { PutList(n, v, d); }
  void Field(const char* n, std::vector<double>& v, const char* d) override { PutList(n, v, d); }
  void Field(const char* n, std::vector<std::string>& v, const char* d) override { PutList(n, v, d); }

 protected:
  void BeginSection(const char* name, const char* doc) override {
    out_ << YAML::Key << name << YAML::Value << YAML::BeginMap;
  }
  void EndSection() override { out_ << YAML::EndMap; }
  int BeginList(const char* name, int current_size, const char* doc) override {
    out_ << YAML::Key << name << YAML::Value << YAML::BeginSeq;
    return -1;
  }
  void BeginListItem(const char* item_name, int index) override { out_ << YAML::BeginMap; }
  void EndList() override { out_ << YAML::EndSeq; }

 private:
  template <typename T>
  void Put(const char* name, const T& value, const char* doc) {
    out_ << YAML::Key << name << YAML::Value << value;
    if (doc && *doc) out_ << YAML::Comment(doc);
  }
  template <typename T>
  void PutList(const char* name, const std::vector<T>& value, const char* doc) {
    out_ << YAML::Key << name << YAML::Value << YAML::Flow << value;
    if (doc && *doc) out_ << YAML::Comment(doc);
  }
  YAML::Emitter out_;
};

YAML::Node SelectSection(const YAML::Node& root, const std::string& section, const std::string& source) {
  if (section.empty()) return root;
  const YAML::Node& const_root = root;
  if (!const_root.IsMap() || !const_root[section].IsDefined()) {
    throw InputError(source, section, "missing section", "a top-level mapping '" + section + "'");
  }
  return const_root[section];
}

}  // namespace

void ApplyYamlText(const OptionsVisit& visit, const std::string& yaml_text, const std::string& source,
                   const std::string& section) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source, LineLocation(e.mark.line + 1), "not valid YAML: " + e.msg);
  }
  if (root.IsNull()) return;  // an empty file changes nothing
  if (!root.IsMap()) throw InputError(source, "", "top level is " + Describe(root), "a mapping");
  try {
    YamlApplier applier(SelectSection(root, section, source), source);
    visit(applier);
    applier.Finish();
  } catch (const YAML::Exception& e) {
    // Every value is checked before yaml-cpp converts it; this is the net under that promise.
    throw InputError(source, LineLocation(e.mark.line + 1), "cannot read the YAML value: " + e.msg);
  }
}

void ApplyYamlFile(const OptionsVisit& visit, const std::string& path, const std::string& section) {
  ApplyYamlText(visit, ReadFileToString(path), path, section);
}

void SetOption(const OptionsVisit& visit, const std::string& dotted_name, const std::string& value,
               const std::string& source) {
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::ParserException& e) {
    throw InputError(source, dotted_name, "value '" + value + "' is not valid YAML: " + e.msg);
  }
  if (value.empty()) parsed = YAML::Node(std::string());
  DottedSetter setter(dotted_name, parsed, source);
  try {
    visit(setter);
  } catch (const YAML::Exception& e) {
    throw InputError(source, dotted_name, "cannot read value '" + value + "': " + e.msg);
  }
  if (!setter.found()) {
    std::string names;
    for (const auto& n : setter.names()) names += (names.empty() ? "" : ", ") + n;
    throw InputError(source, dotted_name, "unknown option", "one of: " + names);
  }
}

void ApplyOverrides(const OptionsVisit& visit, const std::vector<std::string>& assignments, const std::string& source) {
  for (const auto& assignment : assignments) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError(source, assignment, "malformed override", "name=value");
    }
    SetOption(visit, assignment.substr(0, eq), assignment.substr(eq + 1), source);
  }
}

std::string OptionsToYaml(const OptionsVisit& visit) {
  YamlWriter writer;
  visit(writer);
  return writer.Finish();
}

std::vector<OptionInfo> ListOptions(const OptionsVisit& visit) {
  Lister lister;
  visit(lister);
  return lister.options;
}

void RequireOption(bool condition, const std::string& name, const std::string& problem, const std::string& expected) {
  if (!condition) throw InputError("option", name, problem, expected);
}

int OptionVisitor::IndexOfChoice(const char* name, const std::string& text, const std::vector<std::string>& names) {
  return IndexOfName("option", name, text, names);
}

int IndexOfName(const std::string& source, const std::string& key, const std::string& value,
                const std::vector<std::string>& names) {
  RequireChoice(source, key, value, names);
  return static_cast<int>(std::find(names.begin(), names.end(), value) - names.begin());
}

void RequireOneOf(const std::string& value, const std::vector<std::string>& allowed, const std::string& name) {
  RequireChoice("option", name, value, allowed);
}

}  // namespace rrr
