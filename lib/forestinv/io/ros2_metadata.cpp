#include "forestinv/io/ros2_metadata.hpp"

#include <fstream>
#include <sstream>
#include <utility>

#include "forestinv/core/error.hpp"

namespace forestinv::io {
namespace {

struct Node {
  enum class Kind { kNull, kScalar, kMap, kSeq } kind = Kind::kNull;
  std::string scalar;
  std::vector<std::pair<std::string, Node>> map;
  std::vector<Node> seq;
  const Node* Get(const std::string& key) const {
    for (const auto& [k, v] : map) {
      if (k == key) return &v;
    }
    return nullptr;
  }
  std::string Str(const std::string& key) const {
    const Node* n = Get(key);
    return n && n->kind == Kind::kScalar ? n->scalar : std::string();
  }
};

struct Line {
  int number;  // 1-based, for errors
  size_t indent;
  std::string text;  // without the indentation
};

class Parser {
 public:
  Parser(const std::string& text, std::string where) : where_(std::move(where)) {
    std::istringstream in(text);
    std::string s;
    int number = 0;
    while (std::getline(in, s)) {
      ++number;
      if (!s.empty() && s.back() == '\r') s.pop_back();
      const size_t indent = s.find_first_not_of(' ');
      if (indent == std::string::npos || s[indent] == '#') continue;
      if (s.compare(indent, 3, "---") == 0 || s.compare(indent, 3, "...") == 0) continue;
      lines_.push_back({number, indent, s.substr(indent)});
    }
  }

  Node Parse() { return i_ < lines_.size() ? Block(lines_[i_].indent) : Node(); }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    const int line = i_ < lines_.size() ? lines_[i_].number : (lines_.empty() ? 0 : lines_.back().number);
    throw Error(where_ + ": line " + std::to_string(line) + ": " + what);
  }

  static bool IsSeqItem(const std::string& t) { return t == "-" || t.rfind("- ", 0) == 0; }

  // The position of the ':' that ends a mapping key, outside quotes; npos if none.
  static size_t KeyColon(const std::string& t) {
    char quote = 0;
    for (size_t k = 0; k < t.size(); ++k) {
      const char c = t[k];
      if (quote) {
        if (c == quote) quote = 0;
      } else if ((c == '"' || c == '\'') && k == 0) {
        quote = c;
      } else if (c == ':' && (k + 1 == t.size() || t[k + 1] == ' ')) {
        return k;
      }
    }
    return std::string::npos;
  }

  Node Block(size_t indent) {
    return IsSeqItem(lines_[i_].text) ? Sequence(indent) : Mapping(indent);
  }

  Node Sequence(size_t indent) {
    Node n;
    n.kind = Node::Kind::kSeq;
    while (i_ < lines_.size() && lines_[i_].indent == indent && IsSeqItem(lines_[i_].text)) {
      Line& line = lines_[i_];
      const size_t rest = line.text.find_first_not_of(' ', 1);
      if (rest == std::string::npos) {
        ++i_;
        n.seq.push_back(i_ < lines_.size() && lines_[i_].indent > indent ? Block(lines_[i_].indent) : Node());
        continue;
      }
      // "- key: value" opens a map whose keys sit where `key` does.
      line.indent += rest;
      line.text = line.text.substr(rest);
      if (KeyColon(line.text) == std::string::npos && !IsSeqItem(line.text)) {
        n.seq.push_back(ScalarValue(line.text, line.indent));
      } else {
        n.seq.push_back(Block(line.indent));
      }
    }
    return n;
  }

  Node Mapping(size_t indent) {
    Node n;
    n.kind = Node::Kind::kMap;
    while (i_ < lines_.size() && lines_[i_].indent == indent && !IsSeqItem(lines_[i_].text)) {
      const std::string text = lines_[i_].text;
      const size_t colon = KeyColon(text);
      if (colon == std::string::npos) Fail("expected \"key: value\", found \"" + text + "\"");
      std::string key = Unquote(text.substr(0, colon));
      const size_t v = text.find_first_not_of(' ', colon + 1);
      const std::string value = v == std::string::npos ? std::string() : text.substr(v);
      if (value.empty()) {
        ++i_;
        // A sequence may sit at the key's own indentation.
        if (i_ < lines_.size() &&
            (lines_[i_].indent > indent || (lines_[i_].indent == indent && IsSeqItem(lines_[i_].text)))) {
          n.map.emplace_back(std::move(key), Block(lines_[i_].indent));
        } else {
          n.map.emplace_back(std::move(key), Node());
        }
      } else {
        n.map.emplace_back(std::move(key), ScalarValue(value, indent));
      }
    }
    if (i_ < lines_.size() && lines_[i_].indent > indent) Fail("unexpected indentation");
    return n;
  }

  // A scalar starting on the current line (consumed, with any continuation lines).
  Node ScalarValue(const std::string& value, size_t indent) {
    Node n;
    n.kind = Node::Kind::kScalar;
    ++i_;
    if (value[0] == '|' || value[0] == '>') {
      // Block scalar: the more-indented lines that follow.
      std::string s;
      while (i_ < lines_.size() && lines_[i_].indent > indent) {
        s += lines_[i_].text + (value[0] == '|' ? "\n" : " ");
        ++i_;
      }
      n.scalar = s;
      return n;
    }
    std::string joined = value;
    if (value[0] == '"' || value[0] == '\'') {
      // A quoted scalar may continue on the next lines until its closing quote.
      while (!Closed(joined) && i_ < lines_.size()) joined += " " + lines_[i_++].text;
      if (!Closed(joined)) Fail("unterminated quoted string");
    }
    n.scalar = Unquote(joined);
    if (n.scalar == "~" || n.scalar == "null") n.kind = Node::Kind::kNull;
    if (joined == "[]" || joined == "{}") n.kind = joined == "[]" ? Node::Kind::kSeq : Node::Kind::kMap;
    return n;
  }

  static bool Closed(const std::string& s) {
    const char q = s[0];
    for (size_t k = 1; k < s.size(); ++k) {
      if (q == '"' && s[k] == '\\') {
        ++k;
      } else if (s[k] == q) {
        if (q == '\'' && k + 1 < s.size() && s[k + 1] == '\'') {
          ++k;
        } else {
          return true;
        }
      }
    }
    return false;
  }

  static std::string Unquote(const std::string& s) {
    if (s.size() >= 2 && s[0] == '\'') {
      std::string out;
      for (size_t k = 1; k < s.size(); ++k) {
        if (s[k] == '\'' && k + 1 < s.size() && s[k + 1] == '\'') {
          out += '\'';
          ++k;
        } else if (s[k] == '\'') {
          break;
        } else {
          out += s[k];
        }
      }
      return out;
    }
    if (s.size() >= 2 && s[0] == '"') {
      std::string out;
      for (size_t k = 1; k < s.size() && s[k] != '"'; ++k) {
        if (s[k] != '\\' || k + 1 >= s.size()) {
          out += s[k];
          continue;
        }
        const char e = s[++k];
        out += e == 'n' ? '\n' : e == 't' ? '\t' : e == '0' ? '\0' : e;
      }
      return out;
    }
    // A plain scalar ends at " #" (a comment).
    const size_t hash = s.find(" #");
    std::string out = hash == std::string::npos ? s : s.substr(0, hash);
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out;
  }

  std::string where_;
  std::vector<Line> lines_;
  size_t i_ = 0;
};

int64_t ToInt(const std::string& s, const std::string& where, const std::string& key) {
  if (s.empty()) return 0;
  try {
    size_t used = 0;
    const long long v = std::stoll(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  throw Error(where + ": " + key + " = \"" + s + "\" is not an integer");
}

}  // namespace

Ros2BagMetadata ParseRos2Metadata(const std::string& text, const std::string& where) {
  const Node root = Parser(text, where).Parse();
  const Node* info = root.Get("rosbag2_bagfile_information");
  if (!info || info->kind != Node::Kind::kMap) throw Error(where + ": no rosbag2_bagfile_information (not a rosbag2 metadata.yaml)");
  Ros2BagMetadata m;
  m.version = int(ToInt(info->Str("version"), where, "version"));
  m.storage_identifier = info->Str("storage_identifier");
  m.compression_format = info->Str("compression_format");
  m.compression_mode = info->Str("compression_mode");
  m.message_count = uint64_t(ToInt(info->Str("message_count"), where, "message_count"));
  if (const Node* d = info->Get("duration")) m.duration_ns = ToInt(d->Str("nanoseconds"), where, "duration");
  if (const Node* s = info->Get("starting_time")) {
    m.starting_time_ns = ToInt(s->Str("nanoseconds_since_epoch"), where, "starting_time");
  }
  if (const Node* files = info->Get("relative_file_paths")) {
    for (const Node& f : files->seq) {
      if (f.kind == Node::Kind::kScalar) m.relative_file_paths.push_back(f.scalar);
    }
  }
  if (const Node* topics = info->Get("topics_with_message_count")) {
    for (const Node& t : topics->seq) {
      const Node* meta = t.Get("topic_metadata");
      if (!meta) continue;
      Ros2TopicMetadata topic;
      topic.name = meta->Str("name");
      topic.type = meta->Str("type");
      topic.serialization_format = meta->Str("serialization_format");
      topic.message_count = uint64_t(ToInt(t.Str("message_count"), where, "message_count"));
      m.topics.push_back(std::move(topic));
    }
  }
  return m;
}

Ros2BagMetadata ReadRos2Metadata(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseRos2Metadata(text.str(), path);
}

void WriteRos2Metadata(const std::string& path, const Ros2BagMetadata& m) {
  std::ostringstream y;
  y << "rosbag2_bagfile_information:\n";
  y << "  version: " << m.version << "\n";
  y << "  storage_identifier: " << m.storage_identifier << "\n";
  y << "  duration:\n    nanoseconds: " << m.duration_ns << "\n";
  y << "  starting_time:\n    nanoseconds_since_epoch: " << m.starting_time_ns << "\n";
  y << "  message_count: " << m.message_count << "\n";
  y << "  topics_with_message_count:\n";
  for (const auto& t : m.topics) {
    y << "    - topic_metadata:\n";
    y << "        name: " << t.name << "\n";
    y << "        type: " << t.type << "\n";
    y << "        serialization_format: " << t.serialization_format << "\n";
    y << "        offered_qos_profiles: \"\"\n";
    y << "      message_count: " << t.message_count << "\n";
  }
  y << "  compression_format: \"" << m.compression_format << "\"\n";
  y << "  compression_mode: \"" << m.compression_mode << "\"\n";
  y << "  relative_file_paths:\n";
  for (const auto& f : m.relative_file_paths) y << "    - " << f << "\n";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << y.str();
  if (!out.flush()) throw Error(path + ": cannot write");
}

}  // namespace forestinv::io
