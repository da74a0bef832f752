// docs/formats/vr3x_beacon.ksy against the code: its top-level `seq` is
// comms::kBeaconFields (same ids, same order, same sizes and positions in
// bits), each summary type's `seq` is that summary's table, and the summary
// switch has one case per selector the code decodes, to the right type. So
// the Kaitai description cannot drift from the codec. The ksy is read with
// a small YAML-subset reader (block maps and lists, scalars, `|` blocks):
// enough for a .ksy, and no python on the CI machine.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/comms/beacon.hpp"

namespace {

using namespace swarmsat::comms;

struct Node {
  std::string scalar;
  std::vector<std::pair<std::string, std::shared_ptr<Node>>> map;
  std::vector<std::shared_ptr<Node>> list;
  const Node* get(const std::string& k) const {
    for (const auto& [key, v] : map)
      if (key == k) return v.get();
    return nullptr;
  }
};

struct Line {
  int indent;
  std::string text;
};

std::string strip(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

std::string unquote(std::string s) {
  if (s.size() >= 2 && (s.front() == '\'' || s.front() == '"') && s.back() == s.front())
    return s.substr(1, s.size() - 2);
  return s;
}

// Lines with their indentation; comments, blank lines and the bodies of
// `|`/`>` block scalars dropped (their key keeps an empty value).
std::vector<Line> read_lines(const std::string& text) {
  std::vector<Line> out;
  std::istringstream in(text);
  std::string raw;
  int block_indent = -1;  // inside a block scalar deeper than this
  while (std::getline(in, raw)) {
    const std::string t = strip(raw);
    const int indent = static_cast<int>(raw.find_first_not_of(' '));
    if (block_indent >= 0) {
      if (t.empty() || indent > block_indent) continue;
      block_indent = -1;
    }
    if (t.empty() || t[0] == '#') continue;
    std::string s = t;
    // A comment: '#' after a blank, outside quotes (the .ksy has no '#' in strings).
    const size_t hash = s.find(" #");
    if (hash != std::string::npos && s.find('\'') == std::string::npos)
      s = strip(s.substr(0, hash));
    if (s.size() > 1 && (s.back() == '|' || s.back() == '>') && s[s.size() - 2] == ' ') {
      s = strip(s.substr(0, s.size() - 1));
      block_indent = indent;
    }
    out.push_back({indent, s});
  }
  return out;
}

std::shared_ptr<Node> parse_block(std::vector<Line>& l, size_t& i, int indent);

// "key: value" or "key:" (a nested block follows, deeper).
void parse_entry(std::vector<Line>& l, size_t& i, Node& map, int indent) {
  const std::string& t = l[i].text;
  const size_t colon = t.find(':');
  ASSERT_NE(colon, std::string::npos) << "line '" << t << "'";
  const std::string key = unquote(strip(t.substr(0, colon)));
  const std::string value = strip(t.substr(colon + 1));
  ++i;
  auto child = std::make_shared<Node>();
  if (!value.empty()) {
    child->scalar = unquote(value);
  } else if (i < l.size() && l[i].indent > indent) {
    child = parse_block(l, i, l[i].indent);
  }
  map.map.emplace_back(key, child);
}

std::shared_ptr<Node> parse_block(std::vector<Line>& l, size_t& i, int indent) {
  auto n = std::make_shared<Node>();
  while (i < l.size() && l[i].indent == indent) {
    if (l[i].text.rfind("- ", 0) == 0) {
      // A list item: the rest of the line is the item's first entry, two deeper.
      l[i].text = l[i].text.substr(2);
      l[i].indent = indent + 2;
      n->list.push_back(parse_block(l, i, indent + 2));
    } else {
      parse_entry(l, i, *n, indent);
    }
  }
  return n;
}

std::shared_ptr<Node> load_ksy() {
  std::ifstream in(std::string(SWARMSAT_SOURCE_DIR) + "/docs/formats/vr3x_beacon.ksy");
  EXPECT_TRUE(in.good());
  std::ostringstream ss;
  ss << in.rdbuf();
  std::vector<Line> lines = read_lines(ss.str());
  size_t i = 0;
  auto root = parse_block(lines, i, 0);
  EXPECT_EQ(i, lines.size()) << "unparsed from line '" << (i < lines.size() ? lines[i].text : "")
                             << "'";
  return root;
}

struct KsyField {
  std::string id;
  int bits;
};

// Sizes in bits: uN/sN (bytes), bN (bits), or `size: N` (bytes).
std::vector<KsyField> seq_of(const Node* seq) {
  std::vector<KsyField> out;
  if (seq == nullptr) return out;
  for (const auto& e : seq->list) {
    KsyField f{e->get("id") ? e->get("id")->scalar : "?", -1};
    const Node* type = e->get("type");
    const Node* size = e->get("size");
    if (size != nullptr) {
      f.bits = 8 * std::stoi(size->scalar);
    } else if (type != nullptr && type->map.empty()) {
      const std::string& t = type->scalar;
      if (t.size() >= 2 && (t[0] == 'u' || t[0] == 's')) f.bits = 8 * std::stoi(t.substr(1));
      if (t.size() >= 2 && t[0] == 'b') f.bits = std::stoi(t.substr(1));
    }
    out.push_back(f);
  }
  return out;
}

// One table against one ksy seq: names (without the "radiation." prefix),
// order, width and bit position.
template <class S, size_t N>
void expect_same(const std::vector<KsyField>& ksy, const FieldSpec<S> (&table)[N],
                 const std::string& what) {
  ASSERT_EQ(ksy.size(), N) << what << ": the ksy and the code have a different number of fields";
  int pos = 0;
  for (size_t i = 0; i < N; ++i) {
    std::string name = table[i].name;
    name = name.substr(name.find('.') + 1);
    EXPECT_EQ(ksy[i].id, name) << what << " field " << i;
    EXPECT_EQ(ksy[i].bits, table[i].width) << what << " field " << name;
    // Bit position from the most significant bit of the first byte.
    const int code_pos = 8 * table[i].offset + 8 * table[i].size - table[i].shift - table[i].width;
    EXPECT_EQ(pos, code_pos) << what << " field " << name;
    pos += ksy[i].bits > 0 ? ksy[i].bits : 0;
  }
}

// The ksy type that must describe a summary kind, and its table.
void expect_summary_type(const Node* types, SummaryKind k) {
  const auto seq = [&](const char* t) -> std::vector<KsyField> {
    const Node* n = types ? types->get(t) : nullptr;
    EXPECT_NE(n, nullptr) << "no type " << t;
    return n ? seq_of(n->get("seq")) : std::vector<KsyField>{};
  };
  switch (k) {  // no default: a new kind in the code must be added here and to the ksy
    case SummaryKind::radiation:
      expect_same(seq("radiation_summary"), kRadiationFields, "radiation");
      break;
    case SummaryKind::range: expect_same(seq("range_summary"), kRangeFields, "range"); break;
    case SummaryKind::crosslink:
      expect_same(seq("crosslink_summary"), kCrosslinkFields, "crosslink");
      break;
    case SummaryKind::gps: expect_same(seq("gps_summary"), kGpsFields, "gps"); break;
    case SummaryKind::health: expect_same(seq("health_summary"), kHealthFields, "health"); break;
    case SummaryKind::commands:
      expect_same(seq("commands_summary"), kCommandFields, "commands");
      break;
    case SummaryKind::nav: expect_same(seq("nav_summary"), kNavFields, "nav"); break;
    case SummaryKind::raw: break;
  }
}

std::string type_for(SummaryKind k) {
  switch (k) {
    case SummaryKind::radiation: return "radiation_summary";
    case SummaryKind::range: return "range_summary";
    case SummaryKind::crosslink: return "crosslink_summary";
    case SummaryKind::gps: return "gps_summary";
    case SummaryKind::health: return "health_summary";
    case SummaryKind::commands: return "commands_summary";
    case SummaryKind::nav: return "nav_summary";
    case SummaryKind::raw: return "";
  }
  return "";
}

TEST(GroundKsy, MetaIsBigEndian) {
  const auto root = load_ksy();
  const Node* meta = root->get("meta");
  ASSERT_NE(meta, nullptr);
  EXPECT_EQ(meta->get("id")->scalar, "vr3x_beacon");
  EXPECT_EQ(meta->get("endian")->scalar, "be");
  EXPECT_EQ(meta->get("bit-endian")->scalar, "be");
}

TEST(GroundKsy, TopLevelSeqIsTheBeaconFieldTable) {
  const auto root = load_ksy();
  const std::vector<KsyField> seq = seq_of(root->get("seq"));
  expect_same(seq, kBeaconFields, "beacon");
  int bits = 0;
  for (const auto& f : seq) bits += f.bits;
  EXPECT_EQ(bits, static_cast<int>(8 * kBeaconSize));
}

TEST(GroundKsy, EverySummaryTypeIsItsTable) {
  const auto root = load_ksy();
  const Node* types = root->get("types");
  ASSERT_NE(types, nullptr);
  for (SummaryKind k : {SummaryKind::radiation, SummaryKind::range, SummaryKind::crosslink,
                        SummaryKind::gps, SummaryKind::health, SummaryKind::commands, SummaryKind::nav})
    expect_summary_type(types, k);
  for (const auto& [name, t] : types->map) {
    int bits = 0;
    for (const auto& f : seq_of(t->get("seq"))) bits += f.bits;
    EXPECT_EQ(bits, static_cast<int>(8 * kBeaconSummarySize)) << name;
  }
}

TEST(GroundKsy, SummarySwitchHasOneCasePerKnownSelector) {
  const auto root = load_ksy();
  const Node* summary = nullptr;
  for (const auto& e : root->get("seq")->list)
    if (e->get("id")->scalar == "summary") summary = e.get();
  ASSERT_NE(summary, nullptr);
  const Node* type = summary->get("type");
  ASSERT_NE(type, nullptr);
  EXPECT_EQ(type->get("switch-on")->scalar, "summary_selector");
  const Node* cases = type->get("cases");
  ASSERT_NE(cases, nullptr);
  std::map<int, std::string> by_selector;
  for (const auto& [key, v] : cases->map) by_selector[std::stoi(key, nullptr, 0)] = v->scalar;
  for (int s = 0; s < 256; ++s) {
    const SummaryKind k = summary_kind_for(static_cast<uint8_t>(s));
    const auto it = by_selector.find(s);
    if (k == SummaryKind::raw) {
      EXPECT_EQ(it, by_selector.end()) << "selector " << s << " is raw in the code";
    } else {
      ASSERT_NE(it, by_selector.end()) << "selector " << s << " has no case in the ksy";
      EXPECT_EQ(it->second, type_for(k)) << "selector " << s;
    }
  }
}

}  // namespace
