// The document tree's diagnostics, its editing by overrides, its flow text and the messages about
// its nodes (document.hpp): everything of the tree that needs no parser, kept apart from
// document.cpp, the only translation unit that includes yaml-cpp.
#include <algorithm>
#include <cctype>
#include <limits>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "document.hpp"

namespace curesim::config {

namespace {

Entry* FindEntry(Node& mapping, std::string_view key) {
  for (Entry& entry : mapping.entries) {
    if (entry.key_is_scalar && entry.key == key) return &entry;
  }
  return nullptr;
}

constexpr std::size_t kMaxSuggestedKeyLength = 64;

// Optimal-string-alignment distance: insertions, deletions, substitutions, adjacent swaps.
std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

// A plain scalar that reads back the same in any `--set` value: numbers, booleans, plain words.
bool IsSafePlain(const std::string& text) {
  if (text.empty() || text == "-") return false;
  return std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '.' || c == '+' ||
           c == '-';
  });
}

std::string DoubleQuoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          static constexpr char kHex[] = "0123456789abcdef";
          out += "\\x";
          out += kHex[(c >> 4) & 0xf];
          out += kHex[c & 0xf];
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Diagnostics

Diagnostics::Diagnostics(std::string file) { sources_.push_back(std::move(file)); }

int Diagnostics::AddSource(std::string name) {
  sources_.push_back(std::move(name));
  return static_cast<int>(sources_.size()) - 1;
}

void Diagnostics::Add(const Origin& at, std::string key_path, std::string message) {
  entries_.push_back(
      {at, {sources_[at.source], at.line, at.column, std::move(key_path), std::move(message)}});
}

bool Diagnostics::Covers(const std::string& key_path) const {
  return std::any_of(entries_.begin(), entries_.end(), [&](const auto& e) {
    const std::string& path = e.second.key_path;
    return path.starts_with(key_path) &&
           (path.size() == key_path.size() || path[key_path.size()] == '.' ||
            path[key_path.size()] == '[');
  });
}

std::vector<Diagnostic> Diagnostics::Sorted() const {
  const auto sort_key = [](const Origin& o) {
    return std::tuple(o.line == 0, o.source, o.line, o.column);
  };
  auto sorted = entries_;
  std::stable_sort(sorted.begin(), sorted.end(), [&](const auto& a, const auto& b) {
    return sort_key(a.first) < sort_key(b.first);
  });
  std::vector<Diagnostic> out;
  for (auto& entry : sorted) out.push_back(std::move(entry.second));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Editing and flow text

void InsertOverride(const KeyParts& keys, Node value, Node& root) {
  Node* mapping = &root;
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    Entry* entry = FindEntry(*mapping, keys[i].first);
    if (entry == nullptr) {
      mapping->entries.push_back({keys[i].first, true, keys[i].second, {}});
      entry = &mapping->entries.back();
    }
    if (entry->value.kind != Node::Kind::kMapping) {
      entry->value = Node{};
      entry->value.kind = Node::Kind::kMapping;
      entry->value.origin = keys[i].second;
    }
    mapping = &entry->value;
  }
  if (Entry* entry = FindEntry(*mapping, keys.back().first)) {
    entry->value = std::move(value);
  } else {
    mapping->entries.push_back({keys.back().first, true, keys.back().second, std::move(value)});
  }
}

std::string FlowText(const Node& node) {
  switch (node.kind) {
    case Node::Kind::kNull:
      return "null";
    case Node::Kind::kScalar:
      return node.plain && IsSafePlain(node.text) ? node.text : DoubleQuoted(node.text);
    case Node::Kind::kSequence: {
      std::string out = "[";
      for (std::size_t i = 0; i < node.items.size(); ++i) {
        if (i > 0) out += ", ";
        out += FlowText(node.items[i]);
      }
      return out + "]";
    }
    case Node::Kind::kMapping: {
      std::string out = "{";
      for (std::size_t i = 0; i < node.entries.size(); ++i) {
        const std::string& key = node.entries[i].key;
        if (i > 0) out += ", ";
        out +=
            (IsSafePlain(key) ? key : DoubleQuoted(key)) + ": " + FlowText(node.entries[i].value);
      }
      return out + "}";
    }
  }
  return "null";
}

// ---------------------------------------------------------------------------------------------
// Messages

std::string Describe(const Node& node) {
  switch (node.kind) {
    case Node::Kind::kNull:
      return "null";
    case Node::Kind::kSequence:
      return "a sequence";
    case Node::Kind::kMapping:
      return "a mapping";
    case Node::Kind::kScalar:
      break;
  }
  return node.plain ? "'" + node.text + "'" : "the string \"" + node.text + "\"";
}

std::string Position(const Origin& at) {
  return "line " + std::to_string(at.line) + ", column " + std::to_string(at.column);
}

std::string JoinPath(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
}

std::string UnknownKeyMessage(std::string_view key, const std::vector<std::string_view>& known) {
  std::string_view best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (std::string_view candidate : known) {
    // The distance costs |key| x |candidate|; a key this long is no typo of a known one.
    if (key.size() > kMaxSuggestedKeyLength) break;
    const std::size_t distance = EditDistance(key, candidate);
    if (distance < best_distance) {
      best = candidate;
      best_distance = distance;
    }
  }
  if (best_distance <= 2 && best_distance < key.size()) {
    return "unknown key; did you mean '" + std::string(best) + "'?";
  }
  std::string list;
  for (std::string_view candidate : known)
    list += (list.empty() ? "" : ", ") + std::string(candidate);
  return "unknown key; expected one of: " + list;
}

std::vector<const Entry*> UniqueEntries(const Node& mapping, const std::string& prefix,
                                        Diagnostics& diagnostics) {
  std::vector<const Entry*> out;
  for (const Entry& entry : mapping.entries) {
    if (!entry.key_is_scalar) {
      diagnostics.Add(entry.key_origin, prefix, "keys must be plain strings");
      continue;
    }
    const auto first =
        std::find_if(out.begin(), out.end(), [&](const Entry* e) { return e->key == entry.key; });
    if (first != out.end()) {
      diagnostics.Add(entry.key_origin, JoinPath(prefix, entry.key),
                      "duplicate key; first given at " + Position((*first)->key_origin));
      continue;
    }
    out.push_back(&entry);
  }
  return out;
}

}  // namespace curesim::config
