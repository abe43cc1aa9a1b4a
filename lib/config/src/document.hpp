#pragma once
// The YAML document tree the file formats read: every node remembers where it was written (the
// file or which `--set`, line, column), mappings keep duplicate keys, and scalars say whether they
// were plain; the diagnostics collected against those positions; and YAML text out. document.cpp
// is the only translation unit that includes yaml-cpp, so this header declares no yaml-cpp type.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "curesim/common/errors.hpp"

namespace curesim::config {

using common::Diagnostic;

// Where a node was written: a source (0 = the file, then one per `--set`), 1-based line and column.
// Line 0 means no position.
struct Origin {
  int source = 0;
  int line = 0;
  int column = 0;
};

struct Entry;

// A copy of the yaml-cpp tree that keeps positions, duplicate keys and plain/quoted scalars, and
// can be edited (overrides).
struct Node {
  enum class Kind { kNull, kScalar, kSequence, kMapping };
  Kind kind = Kind::kNull;
  std::string text;    // scalar text
  bool plain = false;  // a scalar without quotes or tag: only these can be numbers or booleans
  Origin origin;
  std::vector<Node> items;     // sequence
  std::vector<Entry> entries;  // mapping, in file order, duplicates included
};

struct Entry {
  std::string key;
  bool key_is_scalar = true;
  Origin key_origin;
  Node value;
};

// How parser positions map to origins: file text directly; an override's value text sits on line 1
// of its `--set` string, after `KEY=`.
struct TextSource {
  int source = 0;
  bool override_value = false;
  int column_offset = 0;  // 0-based column of the value text in the override string
};

// A dotted key, one part per mapping level, each with where it was written.
using KeyParts = std::vector<std::pair<std::string, Origin>>;

// Diagnostics against origins; each source index names a file or a `--set`.
class Diagnostics {
 public:
  explicit Diagnostics(std::string file);

  int AddSource(std::string name);
  void Add(const Origin& at, std::string key_path, std::string message);

  // The file the diagnostics are about (source 0).
  const std::string& file() const { return sources_.front(); }
  bool empty() const { return entries_.empty(); }
  std::size_t size() const { return entries_.size(); }

  // Whether a diagnostic concerns `key_path` or something inside it (`key_path.x`, `key_path[2]`).
  bool Covers(const std::string& key_path) const;

  // In reading order: the file top to bottom, then each override, then those without position.
  std::vector<Diagnostic> Sorted() const;

 private:
  std::vector<std::string> sources_;
  std::vector<std::pair<Origin, Diagnostic>> entries_;
};

// The single YAML document of `text`; a parse error (with the parser's position) or a second
// document goes to `diagnostics` under `key_path`. An empty text is a null node at `fallback`.
Node ParseDocument(const std::string& text, const TextSource& src, const Origin& fallback,
                   Diagnostics& diagnostics, const std::string& key_path);

// Puts `value` at the dotted key `keys` into the tree, creating mappings on the way and replacing
// a non-mapping that stands in the way (which a reader then reports as such).
void InsertOverride(const KeyParts& keys, Node value, Node& root);

// YAML flow text that parses back to the same node: the VALUE of `--set KEY=VALUE`. Scalars that
// were quoted, or would not read back alone, are double-quoted (they are strings either way).
std::string FlowText(const Node& node);

// For messages: "null", "a sequence", "a mapping", 'abc', or the string "abc".
std::string Describe(const Node& node);

// "line 3, column 17".
std::string Position(const Origin& at);

// `prefix.key`, or `key` at the top level.
std::string JoinPath(const std::string& prefix, std::string_view key);

// "unknown key; did you mean 'x'?" when one known key is close, else the list of known keys.
std::string UnknownKeyMessage(std::string_view key, const std::vector<std::string_view>& known);

// The entries of a mapping, first occurrences only; reports keys that are not scalars and
// duplicate keys under `prefix`.
std::vector<const Entry*> UniqueEntries(const Node& mapping, const std::string& prefix,
                                        Diagnostics& diagnostics);

// YAML text out, call by call: block mappings, flow sequences, scalars quoted only where YAML
// needs it.
class YamlEmitter {
 public:
  YamlEmitter();
  ~YamlEmitter();
  YamlEmitter(const YamlEmitter&) = delete;
  YamlEmitter& operator=(const YamlEmitter&) = delete;

  void BeginMap();
  void EndMap();
  void BeginSequence();  // block style
  void BeginFlowSequence();
  void EndSequence();
  // A mapping key; the next scalar, mapping or sequence is its value.
  void Key(const std::string& key);
  void Scalar(const std::string& text);
  void Integer(std::int64_t value);

  // The text emitted so far.
  std::string Text() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace curesim::config
