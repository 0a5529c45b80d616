// Xrti 2's per-hart state (xrti2_hart.h): cycle figures, statistics.
#include "xrti2_hart.h"

#include <sstream>

#include "plugin.h"
#include "xrti_encoding.h"
#include "xrti_variants.h"

namespace xrti2 {

using namespace xrti_plugin;

#define EXTENSION_NAME(name, core, rtl) #name
const char* const EXTENSION = XRTI2_VARIANTS(EXTENSION_NAME);  // the family's one variant (spec/variants.toml)
#undef EXTENSION_NAME
const char* const mnemonics[OPS] = {"rtray.s", "rtsave", "rtrestore", "rtnode.s", "rttri.s", "rtany.s", "rtgetf.s", "rtgetx"};

static cycle_table load_cycles() {
  const auto insn = cycle_rows("rtibvh_insn", EXTENSION), exits = cycle_rows("rtibvh_exit", EXTENSION);
  cycle_table table;
  for (unsigned o = 0; o < OPS; o++)
    if (o != unsigned(op::tri) && o != unsigned(op::any))
      table.fixed[o] = cycle_row(insn, "rtibvh_insn", EXTENSION, mnemonics[o]);
  for (unsigned form = 0; form < 2; form++)
    for (unsigned e = 0; e < XRTI2_TRI_EXITS; e++)
      table.tri_exit[form][e] = cycle_row(exits, "rtibvh_exit", EXTENSION,
                                          std::string(mnemonics[unsigned(op::tri) + form]) + ":" + xrti2_triangle_exit_name(e));
  return table;
}

hart_t::hart_t() : cycles(load_cycles()) {
  xrti2_reset(&state);  // Spike calls reset() only under --isa
  add_statistics([this] { return statistics_json(); });
}

std::vector<csr_t_p> hart_t::get_csrs(processor_t& proc) const {
  return {std::make_shared<counter_csr_t>(&proc, CSR_RTBVHCNT, &stats.instructions),
          std::make_shared<counter_csr_t>(&proc, CSR_RTBVHCYCLES, &stats.accelerator_cycles),
          std::make_shared<counter_csr_t>(&proc, CSR_RTNODECNT, &stats.executed[unsigned(op::node)]),
          std::make_shared<counter_csr_t>(&proc, CSR_RTTRICNT, &stats.triangle_tests)};
}

unsigned hart_t::count_triangle(unsigned form, const xrti2_triangle_result& r) {
  stats.tri_exits[form][r.exit]++;
  stats.fp64_fallbacks += (r.flags & RTI_FLAG_FP64_FALLBACK) != 0;
  stats.tie_breaks += (r.flags & RTI_FLAG_TIE_BREAK) != 0;
  return cycles.tri_exit[form][r.exit];
}

std::string hart_t::statistics_json() const {
  if (hart < 0) return "";  // never attached to a hart
  std::ostringstream out;
  out << "{\"hart\": " << hart << ", \"variant\": \"" << EXTENSION << "\"";
  for (unsigned o = 0; o < OPS; o++) out << ", \"" << mnemonics[o] << "\": " << stats.executed[o];
  out << ", \"node_children_hit\": " << stats.node_children_hit << ", \"fp64_fallbacks\": " << stats.fp64_fallbacks
      << ", \"tie_breaks\": " << stats.tie_breaks << ", \"exits\": {";
  for (unsigned form = 0; form < 2; form++) {
    out << (form ? ", " : "") << "\"" << mnemonics[unsigned(op::tri) + form] << "\": {";
    for (unsigned e = 0; e < XRTI2_TRI_EXITS; e++)
      out << (e ? ", " : "") << "\"" << xrti2_triangle_exit_name(e) << "\": " << stats.tri_exits[form][e];
    out << "}";
  }
  out << "}, \"cycles\": {";
  for (unsigned o = 0; o < OPS; o++) out << "\"" << mnemonics[o] << "\": " << stats.cycles[o] << ", ";
  out << "\"total\": " << stats.accelerator_cycles << "}}";  // the sum of cycles[]: count() adds to both
  return out.str();
}

}  // namespace xrti2
