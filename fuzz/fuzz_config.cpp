// Fuzz harness: TOML configs: io::Config (lib/io/config.hpp) and the readers of every section,
// io::read_stack_params, io::read_kinematic_scenario (params_io.hpp), io::read_world_params
// (world_io.hpp), then Config::reject_unknown (as `ffibvs check` / `ffibvs sim` do).
//
// Input: the whole config text, parsed in memory (Config::parse; Config::load is the same parser
// over a file). The config's name is scratch/config.toml, next to a valid ship track track.csv,
// so world.ship_c.file = "track.csv" (model C) resolves. Each reader runs on its own, so a bad
// [camera] does not hide the [world] reader. Contract: parse and every reader return or throw
// InputError (ConfigError, or CsvError for the track file wrapped in a ConfigError).
#include <string>

#include "fuzz_common.hpp"
#include "io/config.hpp"
#include "io/params_io.hpp"
#include "io/world_io.hpp"

namespace ffibvs::fuzz::h_config {

constexpr const char* kName = "config";

constexpr std::string_view kTrack =
    "t_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,roll_rad,pitch_rad,yaw_rad\n"
    "0,0,0,0,5,0,0,0,0,0\n"
    "0.5,2.5,0,0.01,5,0,0.02,0.01,0,0\n"
    "1,5,0,0.02,5,0,0,0.02,0.01,0\n"
    "1.5,7.5,0,0,5,0,-0.02,0.01,0,0.01\n"
    "2,10,0,-0.01,5,0,0,0,0,0\n";

FFIBVS_FUZZ_TARGET(config) {
  static const fuzz::ScratchDir dir(kName);
  static const std::string source = [] {
    fuzz::write_file(dir / "track.csv", kTrack);
    return (dir / "config.toml").string();
  }();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fuzz::expect_loads_or_input_error(kName, [&] {
    const io::Config c = io::Config::parse(text, source);
    fuzz::expect_loads_or_input_error(kName, [&] { (void)io::read_stack_params(c); });
    fuzz::expect_loads_or_input_error(kName, [&] { (void)io::read_kinematic_scenario(c); });
    fuzz::expect_loads_or_input_error(kName, [&] { (void)io::read_world_params(c); });
    c.touch("demo");
    c.reject_unknown();
  });
  return 0;
}

}  // namespace ffibvs::fuzz::h_config
