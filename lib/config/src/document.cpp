// The YAML document tree with positions, its diagnostics and YAML text out (document.hpp): the
// only translation unit that includes yaml-cpp. yaml-cpp's event parser reports the text node by
// node and the tree is built from those events, so that the readers of the file formats never
// see a yaml-cpp type and no input can make the tree larger than its caps.
#include "document.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace curesim::config {

namespace {

Origin At(const TextSource& src, const YAML::Mark& mark, const Origin& fallback) {
  if (mark.is_null()) return fallback;
  if (src.override_value) return {src.source, 1, src.column_offset + mark.pos + 1};
  return {src.source, mark.line + 1, mark.column + 1};
}

// The origin of byte `offset` of `text`, counted as the parser counts (lines end at '\n').
Origin AtOffset(const std::string& text, std::size_t offset, const TextSource& src) {
  if (src.override_value) return {src.source, 1, src.column_offset + static_cast<int>(offset) + 1};
  const std::size_t line_start = text.rfind('\n', offset == 0 ? 0 : offset - 1);
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + offset, '\n'));
  const std::size_t column =
      line_start == std::string::npos || offset == 0 ? offset : offset - line_start - 1;
  return {src.source, line, static_cast<int>(column) + 1};
}

// The caps that keep any input fast and small: a tree is at most a few times its text, and the
// readers recurse no deeper than the tree.
constexpr std::size_t kMaxDocumentBytes = std::size_t{1} << 20;
constexpr std::size_t kMaxOverrideBytes = std::size_t{64} << 10;
constexpr int kMaxDepth = 32;
constexpr std::size_t kMaxNodes = 100000;
// Documents counted after the first, for the message only.
constexpr int kMaxCountedDocuments = 16;

// A problem found while building the tree; ends the parse.
struct BuildError {
  Origin at;
  std::string key_path;
  std::string message;
};

// The first byte YAML does not allow in a file (C0 controls but tab, line feed and carriage
// return; DEL), or npos. yaml-cpp 0.7 reads a NUL as the end of the text but keeps scanning.
std::size_t FirstControlCharacter(const std::string& text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) return i;
  }
  return std::string::npos;
}

// Whether the quoted scalar opening at `open` (a ' or ") is closed before the end of `text`.
// yaml-cpp 0.7 ends an unterminated one at the end of the text instead of failing, so that
// `name: "abc` would swallow the rest of the file.
bool QuoteIsClosed(const std::string& text, std::size_t open) {
  const char quote = text[open];
  for (std::size_t i = open + 1; i < text.size(); ++i) {
    if (quote == '"' && text[i] == '\\') {
      ++i;  // an escape: the next character is not the end
    } else if (text[i] == quote) {
      if (quote == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
        ++i;  // '' is a quote inside a single-quoted scalar
        continue;
      }
      return true;
    }
  }
  return false;
}

// Builds the tree from the parser's events, with the caps above. Anchors and aliases are refused:
// the tree has no shared nodes, and an alias would be a copy (the "billion laughs" shape).
class TreeBuilder : public YAML::EventHandler {
 public:
  TreeBuilder(const std::string& text, const TextSource& src, const Origin& fallback)
      : text_(text), src_(src), fallback_(fallback) {}

  bool has_root() const { return has_root_; }
  Node TakeRoot() { return std::move(root_); }

  // Where the parser stands, as a key path: `time.t_end`, `x[2]`.
  std::string KeyPath() const {
    std::string path;
    for (const Frame& frame : stack_) {
      if (frame.node.kind == Node::Kind::kSequence) {
        path += "[" + std::to_string(frame.node.items.size()) + "]";
      } else if (frame.has_key && frame.key.key_is_scalar) {
        path = JoinPath(path, frame.key.key);
      }
    }
    return path;
  }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    Node node = Leaf(mark, anchor);
    Attach(std::move(node), mark.line);
  }

  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { RefuseAlias(mark); }

  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                const std::string& value) override {
    Node node = Leaf(mark, anchor);
    CheckQuote(mark);
    node.kind = Node::Kind::kScalar;
    node.text = value;
    node.plain = tag == "?";
    Attach(std::move(node), mark.line);
  }

  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    Open(mark, anchor, Node::Kind::kSequence);
  }
  void OnSequenceEnd() override { Close(); }

  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    Open(mark, anchor, Node::Kind::kMapping);
  }
  void OnMapEnd() override { Close(); }

  void OnAnchor(const YAML::Mark& mark, const std::string& name) override {
    Fail(At(src_, mark, Fallback()),
         "anchors (&" + name + ") and aliases are not supported; write the value out");
  }

  [[noreturn]] void RefuseAlias(const YAML::Mark& mark) {
    std::string name;
    if (!mark.is_null() && static_cast<std::size_t>(mark.pos) < text_.size() &&
        text_[mark.pos] == '*') {
      const std::size_t end = text_.find_first_of(" \t\r\n,]}", mark.pos);
      name = text_.substr(mark.pos, std::min<std::size_t>(end, text_.size()) - mark.pos);
    }
    Fail(At(src_, mark, Fallback()), "aliases (" + (name.empty() ? std::string("*") : name) +
                                         ") and anchors are not supported; write the value out");
  }

 private:
  struct Frame {
    Node node;
    int raw_line = 0;  // of the container's start, as the parser counts (0-based)
    bool has_key = false;
    Entry key;  // a mapping's key waiting for its value
    int key_raw_line = 0;
  };

  [[noreturn]] void Fail(const Origin& at, std::string message) const {
    throw BuildError{at, KeyPath(), std::move(message)};
  }

  const Origin& Fallback() const { return stack_.empty() ? fallback_ : stack_.back().node.origin; }

  Node Leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor) {
      Fail(At(src_, mark, Fallback()),
           "anchors and aliases are not supported; write the value out");
    }
    if (++node_count_ > kMaxNodes) {
      Fail(At(src_, mark, Fallback()),
           "more than " + std::to_string(kMaxNodes) + " values; the document is too large");
    }
    Node node;
    node.origin = At(src_, mark, Fallback());
    return node;
  }

  void Open(const YAML::Mark& mark, YAML::anchor_t anchor, Node::Kind kind) {
    Node node = Leaf(mark, anchor);
    if (stack_.size() >= static_cast<std::size_t>(kMaxDepth)) {
      Fail(node.origin, "nested deeper than " + std::to_string(kMaxDepth) + " levels");
    }
    node.kind = kind;
    stack_.push_back({std::move(node), mark.line, false, {}, 0});
  }

  void Close() {
    Frame frame = std::move(stack_.back());
    stack_.pop_back();
    Attach(std::move(frame.node), frame.raw_line);
  }

  // A quoted scalar must close: see QuoteIsClosed. The mark is at the opening quote, or at a tag
  // before it.
  void CheckQuote(const YAML::Mark& mark) const {
    if (mark.is_null() || mark.pos < 0) return;
    std::size_t at = static_cast<std::size_t>(mark.pos);
    if (at < text_.size() && text_[at] == '!') {
      at = text_.find_first_of(" \t\r\n", at);
      if (at != std::string::npos) at = text_.find_first_not_of(" \t\r\n", at);
    }
    if (at >= text_.size() || (text_[at] != '"' && text_[at] != '\'')) return;
    if (!QuoteIsClosed(text_, at)) {
      Fail(AtOffset(text_, at, src_),
           std::string("unterminated quoted string: the closing ") + text_[at] + " is missing");
    }
  }

  void Attach(Node node, int raw_line) {
    if (stack_.empty()) {
      root_ = std::move(node);
      has_root_ = true;
      return;
    }
    Frame& top = stack_.back();
    if (top.node.kind == Node::Kind::kSequence) {
      top.node.items.push_back(std::move(node));
      return;
    }
    if (!top.has_key) {
      top.key = Entry{};
      top.key.key_origin = node.origin;
      top.key.key_is_scalar = node.kind == Node::Kind::kScalar;
      if (top.key.key_is_scalar) top.key.key = std::move(node.text);
      top.key_raw_line = raw_line;
      top.has_key = true;
      return;
    }
    // The parser places an empty value (`key:` at the end of a line) at the next token.
    if (node.kind == Node::Kind::kNull && raw_line != top.key_raw_line) {
      node.origin = top.key.key_origin;
    }
    top.key.value = std::move(node);
    top.node.entries.push_back(std::move(top.key));
    top.has_key = false;
  }

  const std::string& text_;
  TextSource src_;
  Origin fallback_;
  std::vector<Frame> stack_;
  Node root_;
  bool has_root_ = false;
  std::size_t node_count_ = 0;
};

// `inner` (`a.b`, `[2].c`) as a path inside `outer`.
std::string Within(const std::string& outer, const std::string& inner) {
  return inner.starts_with('[') ? outer + inner : JoinPath(outer, inner);
}

// Counts the documents after the first, for the message; builds nothing.
class DocumentCounter : public YAML::EventHandler {
 public:
  YAML::Mark first_mark;  // of the second document's first node, or of its start
  int documents = 0;

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents == 1) first_mark = mark;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { Seen(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { Seen(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string&) override {
    Seen(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    Seen(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    Seen(mark);
  }
  void OnMapEnd() override {}

 private:
  void Seen(const YAML::Mark& mark) {
    if (documents != 1 || seen_node_) return;
    first_mark = mark;
    seen_node_ = true;
  }
  bool seen_node_ = false;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// The tree

Node ParseDocument(const std::string& text, const TextSource& src, const Origin& fallback,
                   Diagnostics& diagnostics, const std::string& key_path) {
  const std::size_t max_bytes = src.override_value ? kMaxOverrideBytes : kMaxDocumentBytes;
  if (text.size() > max_bytes) {
    diagnostics.Add(
        fallback, key_path,
        "is " + std::to_string(text.size()) + " bytes; at most " + std::to_string(max_bytes));
    return Node{};
  }
  if (const std::size_t bad = FirstControlCharacter(text); bad != std::string::npos) {
    static constexpr char kHex[] = "0123456789abcdef";
    const auto c = static_cast<unsigned char>(text[bad]);
    diagnostics.Add(AtOffset(text, bad, src), key_path,
                    std::string("control character 0x") + kHex[c >> 4] + kHex[c & 0xf] +
                        " is not allowed in YAML text");
    return Node{};
  }
  std::istringstream in(text);
  TreeBuilder builder(text, src, fallback);
  try {
    YAML::Parser parser(in);
    parser.HandleNextDocument(builder);
    // One more call only: on some inputs (`,:`) yaml-cpp 0.7 reports empty documents forever.
    DocumentCounter counter;
    try {
      while (counter.documents < kMaxCountedDocuments && parser.HandleNextDocument(counter)) {
      }
    } catch (const YAML::Exception&) {
      // A broken later document is still a later document.
    }
    if (counter.documents > 0) {
      const std::string found = counter.documents < kMaxCountedDocuments
                                    ? std::to_string(counter.documents + 1)
                                    : "more than " + std::to_string(kMaxCountedDocuments);
      diagnostics.Add(At(src, counter.first_mark, fallback), key_path,
                      "expected a single YAML document, found " + found);
    }
  } catch (const BuildError& e) {
    diagnostics.Add(e.at, Within(key_path, e.key_path), e.message);
    return Node{};
  } catch (const YAML::Exception& e) {
    if (e.msg == YAML::ErrorMsg::UNKNOWN_ANCHOR) {
      try {
        builder.RefuseAlias(e.mark);
      } catch (const BuildError& alias) {
        diagnostics.Add(alias.at, Within(key_path, alias.key_path), alias.message);
        return Node{};
      }
    }
    diagnostics.Add(At(src, e.mark, fallback), key_path, e.msg);
    return Node{};
  }
  if (builder.has_root()) return builder.TakeRoot();
  Node empty;
  empty.origin = fallback;
  return empty;
}

// ---------------------------------------------------------------------------------------------
// YAML text out

// yaml-cpp's emitter decides each key's and scalar's style with regular expressions (4.4M
// instructions for a scenario, 3 % of a whole run): this writes the same text itself, in the
// layout yaml-cpp gives these calls (block mappings indented by 2, a block sequence under its
// key indented by 2, "- " items, flow sequences "[a, b]", "{}" and "[]" when empty), and takes
// from yaml-cpp the style of every key or scalar that is not a plain word (the test
// ScenarioToYaml.IsTheTextYamlCppWrites holds the two to the same text).
namespace {

// A word yaml-cpp writes plain in block and flow context alike: letters, digits and "_.+-", a
// leading sign followed by a digit or "." ("-3", "-.inf"), not one of YAML's null words (which
// it quotes). Anything else goes to yaml-cpp.
bool IsPlainWord(std::string_view text) {
  if (text.empty() || text == "null" || text == "Null" || text == "NULL") return false;
  const auto word_char = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '.' || c == '+' || c == '-';
  };
  if (!std::all_of(text.begin(), text.end(), word_char)) return false;
  if (text[0] == '-' || text[0] == '+') {
    return text.size() > 1 && ((text[1] >= '0' && text[1] <= '9') || text[1] == '.');
  }
  return true;
}

// `text` as yaml-cpp writes it as a block mapping's value, or as an item of a flow sequence.
std::string YamlCppScalar(const std::string& text, bool flow) {
  YAML::Emitter out;
  if (flow) {
    out << YAML::Flow << YAML::BeginSeq << text << YAML::EndSeq;
    const std::string_view written(out.c_str());
    return std::string(written.substr(1, written.size() - 2));  // inside "[...]"
  }
  out << YAML::BeginMap << YAML::Key << "k" << YAML::Value << text << YAML::EndMap;
  return std::string(std::string_view(out.c_str()).substr(3));  // after "k: "
}

// `key` as yaml-cpp writes a block mapping's key.
std::string YamlCppKey(const std::string& key) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << key << YAML::Value << "v" << YAML::EndMap;
  const std::string_view written(out.c_str());
  return std::string(written.substr(0, written.size() - 3));  // before ": v"
}

}  // namespace

struct YamlEmitter::Impl {
  enum class Kind { kMap, kBlockSequence, kFlowSequence };
  struct Level {
    Kind kind;
    int indent;  // of a block mapping's keys, or of a block sequence's "- "
    int items = 0;
  };

  // Where a scalar or a flow sequence goes: after its key's "key:", as a block sequence's item
  // or a flow sequence's.
  void StartValue() {
    if (levels.empty()) return;
    Level& level = levels.back();
    if (level.kind == Kind::kFlowSequence) {
      if (level.items > 0) text += ", ";
      ++level.items;
    } else if (level.kind == Kind::kBlockSequence) {
      NewLine(level.indent);
      text += "- ";
      ++level.items;
    } else {
      text += ' ';
    }
  }

  void NewLine(int indent) {
    if (!text.empty()) text += '\n';
    text.append(static_cast<std::size_t>(indent), ' ');
  }

  bool InFlow() const { return !levels.empty() && levels.back().kind == Kind::kFlowSequence; }

  // A block mapping or sequence is a key's value (its entries or items on lines of their own,
  // indented by 2 more than the key) or the document; a flow sequence goes anywhere.
  void Open(Kind kind) {
    int indent = 0;
    if (kind == Kind::kFlowSequence) {
      StartValue();
      text += '[';
    } else if (!levels.empty()) {
      if (levels.back().kind != Kind::kMap) {
        throw std::logic_error("YamlEmitter: a block collection in a sequence");
      }
      indent = levels.back().indent + 2;
    }
    levels.push_back({kind, indent});
  }

  void Close(Kind kind) {
    if (levels.empty() || levels.back().kind != kind) {
      throw std::logic_error("YamlEmitter: unbalanced");
    }
    const Level level = levels.back();
    levels.pop_back();
    if (kind == Kind::kFlowSequence) {
      text += ']';
    } else if (level.items == 0) {
      text += kind == Kind::kMap ? (levels.empty() ? "{}" : " {}") : " []";
    }
  }

  std::vector<Level> levels;
  std::string text;
};

YamlEmitter::YamlEmitter() : impl_(std::make_unique<Impl>()) {}
YamlEmitter::~YamlEmitter() = default;

void YamlEmitter::BeginMap() { impl_->Open(Impl::Kind::kMap); }
void YamlEmitter::EndMap() { impl_->Close(Impl::Kind::kMap); }
void YamlEmitter::BeginSequence() { impl_->Open(Impl::Kind::kBlockSequence); }
void YamlEmitter::BeginFlowSequence() { impl_->Open(Impl::Kind::kFlowSequence); }
void YamlEmitter::EndSequence() {
  impl_->Close(impl_->InFlow() ? Impl::Kind::kFlowSequence : Impl::Kind::kBlockSequence);
}
void YamlEmitter::Key(const std::string& key) {
  if (impl_->levels.empty() || impl_->levels.back().kind != Impl::Kind::kMap)
    throw std::logic_error("YamlEmitter: a key outside a mapping");
  ++impl_->levels.back().items;
  impl_->NewLine(impl_->levels.back().indent);
  impl_->text += IsPlainWord(key) ? key : YamlCppKey(key);
  impl_->text += ':';
}
void YamlEmitter::Scalar(const std::string& text) {
  const bool flow = impl_->InFlow();
  impl_->StartValue();
  impl_->text += IsPlainWord(text) ? text : YamlCppScalar(text, flow);
}
void YamlEmitter::Integer(std::int64_t value) {
  impl_->StartValue();
  impl_->text += std::to_string(value);
}
std::string YamlEmitter::Text() const { return impl_->text; }

}  // namespace curesim::config
