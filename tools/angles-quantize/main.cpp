// SPDX-License-Identifier: GPL-3.0-or-later
// angles-quantize: compress an angle field by quantized angles (Sec. 5.5), or decode one.
// See docs/tools/angles-quantize.md.
#include "common/cli.hpp"

#include <dihedra/apps/quantize.hpp>
#include <dihedra/core/file_io.hpp>
#include <dihedra/format/compressed_field.hpp>

#include <numbers>

namespace {
namespace cli = dihedra::cli;
namespace apps = dihedra::apps;
using V = cli::Stats::Value;
constexpr double kDeg = 180 / std::numbers::pi;
constexpr const char* kContextNames[] = {"none", "column", "closing", "tet", "tet-closing"};

void report(const apps::QuantizeReport& r, const apps::QuantizeOptions& o, const std::string& stats_path) {
  cli::note("{} tets, {} vertices: geometry {:.2f} bits/vertex (codebooks {:.2f}), connectivity {:.2f}, file {:.2f}",
            r.n_tets, r.n_vertices, r.geometry_bpv, r.codebook_bits / std::max<double>(1, r.n_vertices), r.connectivity_bpv, r.total_bpv);
  if (r.reordered) cli::note("tets coded in traversal order: the decoded field lists the same tets in another order");
  if (r.placement)
    cli::note("placement coding: {} of {} vertices sent as coordinates (first tets of components raw, and vertices no candidate kept "
              "positive {})", r.n_raw_vertices, r.n_vertices, o.raw_coordinates ? "raw" : "as offsets from a predicted apex");
  if (r.n_moved_vertices > 0)
    cli::note("placement coding: {} vertices moved after decoding ({}) so that no decoded tet is inverted{}", r.n_moved_vertices,
              o.raw_coordinates ? "chunk pmov, 256 bits each" : "offsets from their decoded positions, at the end of the stream",
              r.repair_fell_back ? " - the repair fell back to the source positions of every vertex: use more bits" : "");
  if (r.n_inverted_decoded > 0)
    cli::warn("placement coding leaves {} decoded tets inverted, as the source positions (vpos) have them", r.n_inverted_decoded);
  if (r.theta_bound)
    cli::note("flattening bound {:.4g} rad ({:.4g} deg) stored for the decoder (chunk bnds): 90% of the sharpest source angle, or the field's BNDS",
              *r.theta_bound, *r.theta_bound * kDeg);
  if (o.noise_shaping && !r.shaped) cli::warn("--shape needs source positions (vpos); the nearest samples were used");
  for (const auto& g : r.groups)
    cli::note("  {} angles: {} bits, {} of {} coded, {:.2f} bits/vertex, error rms {:.3f} deg max {:.3f} deg", g.name, g.bits,
              g.n_coded, g.n_angles, 8.0 * g.bytes / std::max<double>(1, r.n_vertices), g.rms_error * kDeg, g.max_error * kDeg);
  cli::Stats s;
  s.set("stage", "angles-quantize");
  s.set("mode", "encode");
  s.set("options.bits", o.bits);
  s.set("options.boundary_bits", o.boundary_bits);
  s.set("options.entropy", V{o.entropy});
  for (const auto& g : r.groups)
    if (g.context >= 0 && g.context <= 4) s.set("groups." + g.name + ".context", kContextNames[g.context]);
  s.set("options.omit_closing", V{o.omit_closing});
  s.set("reordered", V{r.reordered});
  s.set("shaped", V{r.shaped});
  s.set("placement", V{r.placement});
  s.set("options.raw_coordinates", V{o.raw_coordinates});
  s.set("raw_vertices", V{static_cast<long long>(r.n_raw_vertices)});
  s.set("moved_vertices", V{static_cast<long long>(r.n_moved_vertices)});
  s.set("repair_fell_back", V{r.repair_fell_back});
  s.set("inverted_decoded", V{static_cast<long long>(r.n_inverted_decoded)});
  if (r.theta_bound) s.set("theta_bound", V{*r.theta_bound});
  s.set("options.rate_weight", V{o.rate_weight});
  s.set("n_vertices", V{static_cast<long long>(r.n_vertices)});
  s.set("n_tets", V{static_cast<long long>(r.n_tets)});
  s.set("bits_per_vertex.geometry", V{r.geometry_bpv});
  s.set("bits_per_vertex.codebooks", V{r.codebook_bits / std::max<double>(1, r.n_vertices)});
  s.set("bits_per_vertex.connectivity", V{r.connectivity_bpv});
  s.set("bits_per_vertex.total", V{r.total_bpv});
  s.set("bits.geometry", V{r.geometry_bits});
  s.set("bits.connectivity", V{r.connectivity_bits});
  s.set("bits.total", V{r.total_bits});
  s.set("angle_error_deg.rms", V{r.rms_error * kDeg});
  s.set("angle_error_deg.max", V{r.max_error * kDeg});
  for (const auto& g : r.groups) {
    const std::string k = "groups." + g.name + ".";
    s.set(k + "bits", g.bits);
    s.set(k + "coding", r.placement ? "placement" : g.context < 0 ? "packed" : "range");
    s.set(k + "angles", V{static_cast<long long>(g.n_angles)});
    s.set(k + "coded", V{static_cast<long long>(g.n_coded)});
    s.set(k + "bits_per_vertex", V{8.0 * g.bytes / std::max<double>(1, r.n_vertices)});
    s.set(k + "angle_error_deg.rms", V{g.rms_error * kDeg});
    s.set(k + "angle_error_deg.max", V{g.max_error * kDeg});
  }
  s.set("seconds", V{r.encode_seconds});
  s.write(stats_path);
}
} // namespace

int main(int argc, char** argv) {
  cli::set_program("angles-quantize");
  apps::QuantizeOptions opt;
  std::string in = "-", out = "-", stats_path;
  bool decode = false;
  CLI::App app{"angles-quantize: compress an angle field (.daf) to quantized angles (.dafq), or --decode one back"};
  app.add_option("input", in, "angle field (.daf), or with --decode a compressed field (.dafq); '-' reads stdin")->capture_default_str();
  app.add_option("-o,--output", out, "file to write; '-' writes stdout")->capture_default_str();
  app.add_flag("-d,--decode", decode, "decode a .dafq into a .daf (then angles-flatten | angles2mesh)");
  app.add_option("-b,--bits", opt.bits, "bits per angle (interior angles with --boundary-bits)")->check(CLI::Range(0, 16))->capture_default_str();
  app.add_option("--boundary-bits", opt.boundary_bits, "own codebook with this many bits for the angles on boundary edges")->check(CLI::Range(0, 16));
  app.add_flag("-e,--entropy", opt.entropy, "range-code the indices (adaptive) instead of packing them");
  app.add_option("--context", opt.context, "model of --entropy: auto (the smaller of tet and tet-closing), none, column, closing, tet or tet-closing")
      ->transform(CLI::CheckedTransformer(std::map<std::string, apps::IndexContext>{
          {"none", apps::IndexContext::none}, {"column", apps::IndexContext::column}, {"closing", apps::IndexContext::closing},
          {"tet", apps::IndexContext::tet}, {"tet-closing", apps::IndexContext::tet_closing}, {"auto", apps::IndexContext::automatic}}))
      ->default_str("auto");
  app.add_flag("--omit-closing", opt.omit_closing, "leave out the last angle of every interior edge (recovered from the 2 pi sum)");
  app.add_flag("--shape", opt.noise_shaping, "noise shaping: pick, of the two samples around each angle, the one that flattening undoes best (needs vpos)");
  app.add_option("--shape-lambda", opt.shaping_lambda, "weight of the plain error in --shape")->check(cli::Finite & CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--rate-weight", opt.rate_weight, "with --entropy: rate-distortion optimized indices, this weight per bit (0 = off)")->check(cli::Finite & CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--order", opt.order, "tet order of the code: auto (the smaller file), keep (file order) or traversal")
      ->transform(CLI::CheckedTransformer(std::map<std::string, apps::TetOrdering>{
          {"auto", apps::TetOrdering::automatic}, {"keep", apps::TetOrdering::keep}, {"traversal", apps::TetOrdering::traversal}}))
      ->default_str("auto");
  app.add_flag("--placement", opt.placement,
               "placement coding (.dafq 4.0, or 2.x with --raw-coordinates; needs vpos): per added vertex only the 3 angles on the face it is glued by, "
               "range coded; the other angles follow from the constraints. --bits sets the codebook (2^bits samples over (0, pi))");
  app.add_flag("--raw-coordinates", opt.raw_coordinates,
               "with --placement: send the seed tets, escaped vertices and the repair's moves as raw f64 (coding 2 and chunk pmov, .dafq 2.2) "
               "instead of quantized offsets from predicted positions (coding 4, .dafq 4.0)");
  app.add_option("--stats", stats_path, "write a JSON summary (bits per vertex, errors)");
  return cli::run(app, argc, argv, [&] {
    if (decode) {
      const cli::Stopwatch clock;
      dihedra::InputFile file(in);
      const auto compressed = dihedra::format::read_compressed_field(file.stream(), file.display_name());
      auto field = apps::dequantize(compressed, file.display_name());
      field.provenance.push_back(cli::invocation(argc, argv));
      dihedra::format::write_angle_field(out, field);
      cli::note("decoded {} tets, {} angles in {:.2f} s", field.tets.rows(), field.angles.size(), clock.seconds());
      cli::Stats s;
      s.set("stage", "angles-quantize");
      s.set("mode", "decode");
      s.set("n_tets", V{static_cast<long long>(field.tets.rows())});
      s.set("seconds", V{clock.seconds()});
      s.write(stats_path);
      return cli::ok;
    }
    const auto field = dihedra::format::read_angle_field(in);
    auto q = apps::quantize(field, opt);
    q.file.provenance.push_back(cli::invocation(argc, argv));
    q.report.total_bits = 8.0 * static_cast<double>(dihedra::format::compressed_size(q.file).total);
    q.report.total_bpv = q.report.total_bits / std::max<double>(1, q.report.n_vertices);
    dihedra::format::write_compressed_field(out, q.file);
    report(q.report, opt, stats_path);
    return cli::ok;
  });
}
