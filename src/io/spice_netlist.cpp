#include "io/spice_netlist.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace ohm {

int Netlist::node(const std::string& name) {
  const std::string key = name == "gnd" ? "0" : name;
  const auto [it, added] = index_.try_emplace(key, static_cast<int>(nodes.size()));
  if (added) nodes.push_back(key);
  return it->second;
}

int Netlist::find_node(const std::string& name) const {
  const auto it = index_.find(name == "gnd" ? "0" : name);
  return it == index_.end() ? -1 : it->second;
}

namespace {

std::string number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

}  // namespace

std::string format_spice(const Netlist& n, const SpiceDeck& deck) {
  std::ostringstream out;
  out << (n.title.empty() ? "ohmdem network" : n.title) << "\n";
  for (const std::string& c : n.comments) out << "* " << c << "\n";
  // Klu where ngspice has it (it says "Using KLU ..."); ignored otherwise.
  // reltol far below the 1e-9 the comparison asks for; the .op of a linear
  // circuit is one LU solve that Newton then confirms.
  out << ".options klu reltol=1e-12 vntol=1e-15 abstol=1e-18\n";
  for (const SpiceResistor& r : n.resistors)
    out << r.name << " " << n.nodes[r.a] << " " << n.nodes[r.b] << " " << number(r.ohms) << "\n";
  for (const SpiceSource& v : n.voltage_sources)
    out << v.name << " " << n.nodes[v.plus] << " " << n.nodes[v.minus] << " DC " << number(v.value) << "\n";
  for (const SpiceSource& i : n.current_sources)
    out << i.name << " " << n.nodes[i.plus] << " " << n.nodes[i.minus] << " DC " << number(i.value) << "\n";
  out << ".op\n";
  if (!deck.data_file.empty()) {
    // savecurrents adds every device current (@r0[i], ...) to the vectors.
    out << ".options savecurrents\n"
        << ".control\n"
        << "run\n"
        << "set filetype=ascii\n"
        << "write " << deck.data_file << "\n"
        << "quit\n"
        << ".endc\n";
  }
  out << ".end\n";
  return out.str();
}

double parse_spice_value(const std::string& token, const std::string& what) {
  const std::string t = spice_lower(token);
  double v = 0.0;
  const char* begin = t.data();
  const char* end = t.data() + t.size();
  const auto [rest, ec] = std::from_chars(begin, end, v);
  if (ec == std::errc::result_out_of_range) throw InputError(what + ": '" + token + "' is out of range");
  if (ec != std::errc() || rest == begin) throw InputError(what + ": '" + token + "' is not a number");
  const std::string mantissa(begin, rest), suffix(rest, end);
  int shift = 0;  // the scale as a power of ten, applied to the text so that "10u" reads as 10e-6 exactly
  double factor = 1.0;
  std::size_t used = 0;
  if (suffix.rfind("meg", 0) == 0) shift = 6, used = 3;
  else if (suffix.rfind("mil", 0) == 0) factor = 25.4e-6, used = 3;
  else if (!suffix.empty()) {
    used = 1;
    switch (suffix[0]) {
      case 't': shift = 12; break;
      case 'g': shift = 9; break;
      case 'k': shift = 3; break;
      case 'm': shift = -3; break;
      case 'u': shift = -6; break;
      case 'n': shift = -9; break;
      case 'p': shift = -12; break;
      case 'f': shift = -15; break;
      case 'a': shift = -18; break;
      default: used = 0;
    }
  }
  // What follows the scale can only be unit letters (ohm, v, a).
  for (std::size_t k = used; k < suffix.size(); ++k)
    if (!std::isalpha(static_cast<unsigned char>(suffix[k])))
      throw InputError(what + ": '" + token + "' is not a number (unexpected '" + suffix.substr(k) + "')");
  if (shift != 0) {
    const std::size_t e = mantissa.find('e');
    const std::string digits = mantissa.substr(0, e);
    const long exponent = (e == std::string::npos ? 0 : std::stol(mantissa.substr(e + 1))) + shift;
    const std::string scaled = digits + "e" + std::to_string(exponent);
    if (std::from_chars(scaled.data(), scaled.data() + scaled.size(), v).ec != std::errc())
      throw InputError(what + ": '" + token + "' is out of range");
  }
  v *= factor;
  if (!std::isfinite(v)) throw InputError(what + ": '" + token + "' is not finite");
  return v;
}

namespace {

struct Card {
  int line = 0;
  std::vector<std::string> words;
};

bool valid_name(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

// Lines -> cards: comments dropped, continuations joined, .control skipped.
std::vector<Card> read_cards(const std::string& text, const std::string& source, std::string& title) {
  std::vector<Card> cards;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool in_control = false, ended = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == 1) {
      title = line;
      continue;
    }
    if (const auto semicolon = line.find(';'); semicolon != std::string::npos) line.erase(semicolon);
    std::istringstream words(spice_lower(line));
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (w.empty() || w[0][0] == '*') continue;
    const std::string where = source + ":" + std::to_string(number);
    if (ended) throw InputError(where + ": text after .end");
    if (in_control) {
      if (w[0] == ".endc") in_control = false;
      continue;
    }
    if (w[0] == ".control") {
      in_control = true;
      continue;
    }
    if (w[0][0] == '+') {
      if (cards.empty()) throw InputError(where + ": a continuation line (+) with no card before it");
      w[0].erase(0, 1);
      auto& words_before = cards.back().words;
      for (const std::string& x : w)
        if (!x.empty()) words_before.push_back(x);
      continue;
    }
    if (w[0] == ".end") {
      ended = true;
      continue;
    }
    cards.push_back({number, std::move(w)});
  }
  if (in_control) throw InputError(source + ": a .control block without .endc");
  return cards;
}

}  // namespace

Netlist parse_spice(const std::string& text, const std::string& source) {
  Netlist n;
  std::vector<Card> cards = read_cards(text, source, n.title);
  std::unordered_map<std::string, int> seen;  // device name -> line
  for (const Card& card : cards) {
    const std::string where = source + ":" + std::to_string(card.line);
    const std::vector<std::string>& w = card.words;
    const std::string& name = w[0];
    if (name[0] == '.') {
      if (name == ".op" || name == ".options" || name == ".option" || name == ".title") continue;
      throw InputError(where + ": '" + name + "' is not in the subset ohmdem reads (R, V, I, .op, .options, .end)");
    }
    const char kind = name[0];
    if (kind != 'r' && kind != 'v' && kind != 'i')
      throw InputError(where + ": device '" + name + "' is not a resistor (R), voltage source (V) or current source (I)");
    if (!valid_name(name)) throw InputError(where + ": bad device name '" + name + "' (letters, digits and _ only)");
    if (const auto [it, added] = seen.try_emplace(name, card.line); !added)
      throw InputError(where + ": device '" + name + "' is already defined at line " + std::to_string(it->second));
    // value position: after the two nodes, optionally after "dc".
    std::size_t value_at = 3;
    if (kind != 'r' && w.size() > 3 && w[3] == "dc") value_at = 4;
    if (w.size() != value_at + 1)
      throw InputError(where + ": '" + name + "' needs " +
                       (kind == 'r' ? "two nodes and a value (Rname n1 n2 ohms)"
                                    : "two nodes and a value (" + std::string(1, static_cast<char>(std::toupper(kind))) +
                                          "name n+ n- [DC] value)") +
                       ", got " + std::to_string(w.size() - 1) + " fields");
    for (int k : {1, 2})
      if (!valid_name(w[k])) throw InputError(where + ": bad node name '" + w[k] + "' (letters, digits and _ only)");
    const double value = parse_spice_value(w[value_at], where + ": value of '" + name + "'");
    const int a = n.node(w[1]), b = n.node(w[2]);
    if (kind == 'r') {
      if (!(value > 0)) throw InputError(where + ": resistor '" + name + "' must have a positive value, got " + w[3]);
      if (a == b) throw InputError(where + ": resistor '" + name + "' has both ends on node " + w[1]);
      n.resistors.push_back({name, a, b, value, card.line});
    } else {
      if (a == b) throw InputError(where + ": source '" + name + "' has both ends on node " + w[1]);
      (kind == 'v' ? n.voltage_sources : n.current_sources).push_back({name, a, b, value, card.line});
    }
  }
  if (n.resistors.empty()) throw InputError(source + ": no resistors");
  return n;
}

Netlist read_spice_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError("cannot read netlist '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_spice(text.str(), path);
}

std::string spice_lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace ohm
