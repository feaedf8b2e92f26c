// The fast path of the spec loader for JSON text (docs/spec_format.md, "JSON"): a JSON
// document read with nlohmann's SAX parser into a tree of JsonNode handles that offers the
// part of YAML::Node's interface the validator reads (spec.cpp's Parser runs unchanged over
// either), with the same scalars, tags and source positions yaml-cpp gives the same text. So
// a JSON spec is validated by the one validator and its errors read as before, at a fraction of
// yaml-cpp's cost (parse_spec of 30 000 boxes: 0.25-0.45 s instead of 0.9-1.2 s).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <deque>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace mvltl::spec::detail {

struct JsonValue;

/// A handle to one value of a JsonDocument (a pointer: copies are cheap, as YAML::Node's);
/// a missing key or index gives the undefined handle. Valid while its document lives.
class JsonNode {
 public:
  using Entries = std::vector<std::pair<JsonNode, JsonNode>>;

  JsonNode() = default;
  explicit JsonNode(const JsonValue* v) : v_(v) {}

  bool IsDefined() const { return v_ != nullptr; }
  bool IsNull() const;
  bool IsScalar() const;
  bool IsSequence() const;
  bool IsMap() const;
  /// yaml-cpp's non-specific tags: "!" for a quoted scalar (a JSON string or key), "?" else.
  std::string Tag() const;
  /// The scalar's text: a string's value, a number as written, true or false; "" else.
  const std::string& Scalar() const;
  /// Where the value starts (0-based line and column, bytes); null_mark when undefined.
  YAML::Mark Mark() const;
  std::size_t size() const;  ///< items of a list, entries of a mapping, else 0
  JsonNode operator[](std::size_t i) const;
  /// The first entry with this key (a mapping may hold duplicates: the validator rejects them).
  JsonNode operator[](const std::string& key) const;
  Entries::const_iterator begin() const;  ///< a mapping's entries in order (empty otherwise)
  Entries::const_iterator end() const;

 private:
  const JsonValue* v_ = nullptr;
};

struct JsonValue {
  enum class Kind { null, scalar, sequence, map };
  Kind kind = Kind::null;
  bool quoted = false;
  int line = 0, column = 0;  // 0-based
  std::string scalar;
  std::vector<JsonNode> items;
  JsonNode::Entries entries;
};

/// A parsed JSON document; owns the values its handles point to (not copyable: they would
/// point into the original).
class JsonDocument {
 public:
  JsonDocument() = default;
  JsonDocument(const JsonDocument&) = delete;
  JsonDocument& operator=(const JsonDocument&) = delete;
  JsonNode root() const { return root_; }

 private:
  friend struct JsonBuilder;
  std::deque<JsonValue> values_;  // (a deque: handles stay valid as it grows)
  JsonNode root_;
};

/// `text` as one strict JSON document (RFC 8259: no comments, no trailing commas, nothing
/// after it), or nullptr when it is not one: the caller then reads it as YAML, which gives
/// the errors it always gave. Duplicate keys are kept, in order, as yaml-cpp keeps them.
std::unique_ptr<JsonDocument> read_json(const std::string& text);

// Scalar conversions with yaml-cpp's rules (YAML::convert<T>::decode), for both kinds of node.
bool decode(const YAML::Node& n, double& v);
bool decode(const YAML::Node& n, long long& v);
bool decode(const YAML::Node& n, bool& v);
bool decode(const JsonNode& n, double& v);
bool decode(const JsonNode& n, long long& v);
bool decode(const JsonNode& n, bool& v);

}  // namespace mvltl::spec::detail
