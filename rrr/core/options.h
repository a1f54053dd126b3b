// rrr/core/options: the Options + Check() + YAML-override pattern of every component.
//
// A component's options are a plain struct with commented defaults that declares each of
// its fields once, in Visit(), and validates them in Check():
//
//   struct BankOptions {
//     double novelty_threshold = 0.98;  // admit a frame when max cosine to the bank is below
//     int max_keyframes = 100;          // bank capacity M_max
//     void Visit(OptionVisitor& v) {
//       v.Field("novelty_threshold", novelty_threshold, "admission threshold tau");
//       v.Field("max_keyframes", max_keyframes, "bank capacity M_max");
//     }
//     void Check() const;               // throws InputError naming the field
//   };
//
// Nested structs are visited with v.Section("bank", bank) and addressed by dotted names
// ("bank.novelty_threshold") in YAML files, in --set name=value overrides and in the
// resolved-options YAML that every run writes. A list of structs (v.SectionList("mixture",
// entries)) is a YAML sequence of mappings; a file replaces the whole list, and its items are
// addressed as "mixture[2].weight" in overrides and error messages. Unknown keys and wrongly typed values are
// InputErrors that name the key, so a typo never silently falls back to a default. Modes are enums
// (v.EnumField("scale", scale, {"bridge", "carry", "depth_ransac"}, doc)), spelled by name only here
// at the options boundary; an unknown name is an InputError listing the valid ones.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace rrr {

class OptionVisitor {
 public:
  virtual ~OptionVisitor() = default;
  virtual void Field(const char* name, bool& value, const char* doc) = 0;
  virtual void Field(const char* name, int& value, const char* doc) = 0;
  virtual void Field(const char* name, int64_t& value, const char* doc) = 0;
  virtual void Field(const char* name, double& value, const char* doc) = 0;
  virtual void Field(const char* name, std::string& value, const char* doc) = 0;
  virtual void Field(const char* name, std::vector<int>& value, const char* doc) = 0;
  virtual void Field(const char* name, std::vector<double>& value, const char* doc) = 0;
  virtual void Field(const char* name, std::vector<std::string>& value, const char* doc) = 0;
  // A string that must be one of `allowed`. Visitors that read values reject any other with an
  // InputError naming the source, the key and the choices; the others see a plain string field.
  virtual void Choice(const char* name, std::string& value, const std::vector<std::string>& allowed, const char* doc) {
    Field(name, value, doc);
  }

  // An enum field, read and written as its name: names[i] is the name of the enumerator with value i.
  template <typename E>
  void EnumField(const char* name, E& value, const std::vector<std::string>& names, const char* doc) {
    std::string text = names.at(static_cast<std::size_t>(value));
    Choice(name, text, names, doc);
    value = static_cast<E>(IndexOfChoice(name, text, names));
  }

  // A nested options struct whose fields are addressed as "<name>.<field>".
  template <typename T>
  void Section(const char* name, T& options, const char* doc = "") {
    BeginSection(name, doc);
    options.Visit(*this);
    EndSection();
  }

  // A list of nested options structs, each item visited as a section named "<name>[i]".
  template <typename T>
  void SectionList(const char* name, std::vector<T>& items, const char* doc = "") {
    const int replace = BeginList(name, static_cast<int>(items.size()), doc);
    if (replace >= 0) items.assign(static_cast<std::size_t>(replace), T{});
    for (int i = 0; i < static_cast<int>(items.size()); ++i) {
      const std::string item = std::string(name) + "[" + std::to_string(i) + "]";
      BeginListItem(item.c_str(), i);
      items[static_cast<std::size_t>(i)].Visit(*this);
      EndSection();
    }
    EndList();
  }

 protected:
  virtual void BeginSection(const char* name, const char* doc) = 0;
  virtual void EndSection() = 0;
  // Lists: BeginList returns -1 to visit the items as they are, or N >= 0 to replace them with N
  // default items first (a visitor that reads a new list returns its length); each item is
  // visited between BeginListItem and EndSection.
  virtual int BeginList(const char* name, int current_size, const char* doc) = 0;
  virtual void BeginListItem(const char* item_name, int index) = 0;
  virtual void EndList() = 0;

 private:
  // Position of `text` in `names`; InputError listing the names when it is not one of them.
  static int IndexOfChoice(const char* name, const std::string& text, const std::vector<std::string>& names);
};

using OptionsVisit = std::function<void(OptionVisitor&)>;

// One option as listed by ListOptions (for --help texts and docs).
struct OptionInfo {
  std::string name;   // dotted name
  std::string type;   // bool, int, int64, double, string, [int], [double], [string]
  std::string value;  // current value, YAML-formatted
  std::string doc;
};

// Non-template core; the templates below adapt any struct with Visit().
void ApplyYamlText(const OptionsVisit& visit, const std::string& yaml_text, const std::string& source,
                   const std::string& section = "");
void ApplyYamlFile(const OptionsVisit& visit, const std::string& path, const std::string& section = "");
void SetOption(const OptionsVisit& visit, const std::string& dotted_name, const std::string& value,
               const std::string& source = "--set");
// Applies "name=value" overrides in order.
void ApplyOverrides(const OptionsVisit& visit, const std::vector<std::string>& assignments,
                    const std::string& source = "--set");
std::string OptionsToYaml(const OptionsVisit& visit);
std::vector<OptionInfo> ListOptions(const OptionsVisit& visit);

template <typename T>
OptionsVisit VisitOf(T& options) {
  return [&options](OptionVisitor& v) { options.Visit(v); };
}
// Loads `path` (or its top-level `section` when given) over `options`, then calls Check().
template <typename T>
void LoadOptionsFile(T& options, const std::string& path, const std::string& section = "") {
  ApplyYamlFile(VisitOf(options), path, section);
  options.Check();
}
template <typename T>
std::string ToYaml(T& options) {
  return OptionsToYaml(VisitOf(options));
}

// Helpers for Check() implementations: each throws InputError("option", name, ...).
void RequireOption(bool condition, const std::string& name, const std::string& problem, const std::string& expected);
void RequireOneOf(const std::string& value, const std::vector<std::string>& allowed, const std::string& name);
// "a, b, c".
std::string JoinChoices(const std::vector<std::string>& choices);

// Position of `value` in `names`; InputError of `source` at `key` listing the names otherwise. For
// enum values named outside an options struct (a program's flag, a file's field).
int IndexOfName(const std::string& source, const std::string& key, const std::string& value,
                const std::vector<std::string>& names);
template <typename E>
E EnumFromName(const std::string& source, const std::string& key, const std::string& value,
               const std::vector<std::string>& names) {
  return static_cast<E>(IndexOfName(source, key, value, names));
}

}  // namespace rrr
