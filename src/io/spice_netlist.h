#pragma once
// Resistor networks in SPICE's netlist language, the subset ohmdem writes and
// reads (ngspice manual, ch. 2-4):
//   first line          the title (SPICE always takes line 1 as the title)
//   * text              a comment; "; text" ends a card with a comment
//   + ...               continues the previous card
//   Rname n1 n2 value   a resistor, ohm
//   Vname n+ n- [DC] v  a voltage source, V(n+) - V(n-) = v
//   Iname n+ n- [DC] i  a current source, i flows from n+ through it to n-
//   .op .options .end   accepted; a .control ... .endc block is skipped
// Names are case-insensitive (kept lower case), node 0 (or gnd) is ground,
// values take SI suffixes (f p n u m k meg g t, and mil) and may carry unit
// letters after them (1kohm, 10uV). Anything else is an error naming the line.
#include <string>
#include <unordered_map>
#include <vector>

namespace ohm {

struct SpiceResistor {
  std::string name;  // "r12"
  int a = 0, b = 0;  // node indices
  double ohms = 0.0;
  int line = 0;      // where it was read (0: built in memory)
};

struct SpiceSource {
  std::string name;
  int plus = 0, minus = 0;
  double value = 0.0;  // V or A
  int line = 0;
};

struct Netlist {
  std::string title;
  std::vector<std::string> comments;  // written as "* ..." after the title
  std::vector<std::string> nodes;     // nodes[0] == "0", ground
  std::vector<SpiceResistor> resistors;
  std::vector<SpiceSource> voltage_sources, current_sources;

  Netlist() : nodes{"0"}, index_{{"0", 0}} {}
  // The index of a node, added if new ("gnd" is node 0).
  int node(const std::string& name);
  // -1 if there is no such node.
  int find_node(const std::string& name) const;

 private:
  std::unordered_map<std::string, int> index_;  // node name -> index
};

// What the deck asks ngspice to do beyond the circuit.
struct SpiceDeck {
  // Written into a .control block that runs the operating point and writes
  // every node voltage and device current, ASCII, to this file (relative to
  // ngspice's working directory). Empty: no .control block, just .op.
  std::string data_file;
};

// Every value with 17 significant digits, so that reading it back gives the
// same double.
std::string format_spice(const Netlist& n, const SpiceDeck& deck);

// source: the file name used in error messages ("netlists/x.cir").
// Throws InputError "source:line: what" for anything outside the subset.
Netlist parse_spice(const std::string& text, const std::string& source);
Netlist read_spice_file(const std::string& path);  // throws FileError if unreadable

// A SPICE number with an optional scale suffix and unit letters: "2.2meg",
// "10u", "1kohm", "1e-3". Throws InputError with `what` if it is not one.
double parse_spice_value(const std::string& token, const std::string& what);

// s in lower case: SPICE's names, keywords and suffixes ignore case, and so
// do ngspice's output files.
std::string spice_lower(std::string s);

}  // namespace ohm
