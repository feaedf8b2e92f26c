// JSON text into JsonNode handles (json_node.hpp): nlohmann's SAX parser checks the syntax and
// reports the values in document order; a cursor over the text follows it, token by token, for
// each value's position and a number's text as written.
#include "json_node.hpp"

#include <nlohmann/json.hpp>

#include <sstream>
#include <string_view>

namespace mvltl::spec::detail {

namespace {
const std::string kEmpty;
const JsonNode::Entries kNoEntries;
}  // namespace

bool JsonNode::IsNull() const { return v_ && v_->kind == JsonValue::Kind::null; }
bool JsonNode::IsScalar() const { return v_ && v_->kind == JsonValue::Kind::scalar; }
bool JsonNode::IsSequence() const { return v_ && v_->kind == JsonValue::Kind::sequence; }
bool JsonNode::IsMap() const { return v_ && v_->kind == JsonValue::Kind::map; }
std::string JsonNode::Tag() const { return v_ && v_->quoted ? "!" : "?"; }
const std::string& JsonNode::Scalar() const { return v_ ? v_->scalar : kEmpty; }

YAML::Mark JsonNode::Mark() const {
  if (!v_) return YAML::Mark::null_mark();
  YAML::Mark m;
  m.line = v_->line;
  m.column = v_->column;
  return m;
}

std::size_t JsonNode::size() const {
  if (IsSequence()) return v_->items.size();
  if (IsMap()) return v_->entries.size();
  return 0;
}

JsonNode JsonNode::operator[](std::size_t i) const {
  return IsSequence() && i < v_->items.size() ? v_->items[i] : JsonNode();
}

JsonNode JsonNode::operator[](const std::string& key) const {
  if (IsMap())
    for (const auto& [k, v] : v_->entries)
      if (k.Scalar() == key) return v;
  return JsonNode();
}

JsonNode::Entries::const_iterator JsonNode::begin() const { return IsMap() ? v_->entries.begin() : kNoEntries.begin(); }
JsonNode::Entries::const_iterator JsonNode::end() const { return IsMap() ? v_->entries.end() : kNoEntries.end(); }

// The SAX handler (nlohmann's json_sax interface): each event adds a value at the cursor.
struct JsonBuilder {
  using json = nlohmann::json;
  const std::string& text;
  JsonDocument& doc;
  std::vector<JsonValue*> open;  // the lists and mappings being filled
  JsonNode key_;                 // the key of the mapping entry whose value comes next
  std::size_t pos = 0;
  int line = 0, column = 0;

  // Past blanks and the separators , and : (the SAX parser has checked where they stand).
  void skip_separators() {
    for (; pos < text.size(); ++pos, ++column) {
      const char c = text[pos];
      if (c == '\n') {
        ++line;
        column = -1;
      } else if (c != ' ' && c != '\t' && c != '\r' && c != ',' && c != ':') {
        break;
      }
    }
  }
  void advance(std::size_t n) { pos += n, column += static_cast<int>(n); }
  void skip_string() {  // from the opening quote past the closing one (no newline inside)
    std::size_t i = pos + 1;
    while (i < text.size() && text[i] != '"') i += text[i] == '\\' ? 2 : 1;
    advance(i + 1 - pos);
  }

  JsonValue& add(JsonValue::Kind kind) {
    skip_separators();
    JsonValue& v = doc.values_.emplace_back();
    v.kind = kind;
    v.line = line;
    v.column = column;
    const JsonNode node(&v);
    if (open.empty()) doc.root_ = node;
    else if (open.back()->kind == JsonValue::Kind::sequence) open.back()->items.push_back(node);
    else open.back()->entries.emplace_back(key_, node);
    return v;
  }
  bool scalar(std::string s, std::size_t length) {
    add(JsonValue::Kind::scalar).scalar = std::move(s);
    advance(length);
    return true;
  }
  bool number() {
    skip_separators();
    std::size_t end = pos;
    while (end < text.size() && std::string_view("+-0123456789.eE").find(text[end]) != std::string_view::npos) ++end;
    const std::size_t start = pos;
    return scalar(text.substr(start, end - start), end - start);
  }

  bool null() {
    add(JsonValue::Kind::null);
    advance(4);
    return true;
  }
  bool boolean(bool b) { return b ? scalar("true", 4) : scalar("false", 5); }
  bool number_integer(json::number_integer_t) { return number(); }
  bool number_unsigned(json::number_unsigned_t) { return number(); }
  bool number_float(json::number_float_t, const json::string_t&) { return number(); }
  bool string(json::string_t& s) {
    JsonValue& v = add(JsonValue::Kind::scalar);
    v.quoted = true;
    v.scalar = std::move(s);
    skip_string();
    return true;
  }
  bool binary(json::binary_t&) { return false; }  // (not in JSON text)
  bool start_object(std::size_t) { return start(JsonValue::Kind::map); }
  bool start_array(std::size_t) { return start(JsonValue::Kind::sequence); }
  bool start(JsonValue::Kind kind) {
    JsonValue& v = add(kind);
    advance(1);
    open.push_back(&v);
    return true;
  }
  bool end_object() { return end(); }
  bool end_array() { return end(); }
  bool end() {
    skip_separators();
    advance(1);
    open.pop_back();
    return true;
  }
  bool key(json::string_t& s) {
    skip_separators();
    JsonValue& k = doc.values_.emplace_back();
    k.kind = JsonValue::Kind::scalar;
    k.quoted = true;
    k.line = line;
    k.column = column;
    k.scalar = std::move(s);
    key_ = JsonNode(&k);
    skip_string();
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) { return false; }
};

std::unique_ptr<JsonDocument> read_json(const std::string& text) {
  auto doc = std::make_unique<JsonDocument>();
  JsonBuilder builder{text, *doc, {}, {}};
  if (!nlohmann::json::sax_parse(text, &builder)) return nullptr;
  return doc;
}

// yaml-cpp's conversion of a plain scalar (YAML_DEFINE_CONVERT_STREAMABLE in
// yaml-cpp/node/convert.h) for the text of a JSON number, which never spells .inf or .nan.
template <class T>
bool decode_number(const JsonNode& n, T& v) {
  if (!n.IsScalar()) return false;
  std::stringstream stream(n.Scalar());
  stream.unsetf(std::ios::dec);
  return YAML::conversion::ConvertStreamTo(stream, v);
}

bool decode(const YAML::Node& n, double& v) { return YAML::convert<double>::decode(n, v); }
bool decode(const YAML::Node& n, long long& v) { return YAML::convert<long long>::decode(n, v); }
bool decode(const YAML::Node& n, bool& v) { return YAML::convert<bool>::decode(n, v); }
bool decode(const JsonNode& n, double& v) { return decode_number(n, v); }
bool decode(const JsonNode& n, long long& v) { return decode_number(n, v); }
bool decode(const JsonNode& n, bool& v) {
  if (!n.IsScalar() || (n.Scalar() != "true" && n.Scalar() != "false")) return false;
  v = n.Scalar() == "true";
  return true;
}

}  // namespace mvltl::spec::detail
