// scenes/README.md, generated from the loader's key table (io/scene_keys.h); test_scene keeps it in sync.
#include <sstream>

#include "io/scene.h"
#include "io/scene_keys.h"

namespace vksph::io {
namespace {

using keys::Key;
using keys::Type;

std::string type_text(const Key& k) {
  switch (k.type) {
    case Type::integer: return "integer";
    case Type::real: return "float";
    case Type::boolean: return "bool";
    case Type::enumeration: return "string";
    case Type::string: return "string";
    case Type::vector: return "vector";
    case Type::bool_vector: return "bool vector";
    case Type::string_list: return "array of strings";
    case Type::real4: return "4 numbers";
    case Type::path: return "file";
  }
  return "";
}

// `text`, built by appending (GCC 12 warns falsely on chains of operator+ here).
std::string code(const std::string& text) {
  std::string r = "`";
  r += text;
  r += '`';
  return r;
}

std::string quote(std::string_view text) {
  std::string r = "\"";
  r += text;
  r += '"';
  return r;
}

std::string default_text(const Key& k, const Scene& d) {
  if (k.required) return "**required**";
  if (!k.default_doc.empty()) return std::string(k.default_doc);
  keys::Value v = k.get(d, 0);
  switch (k.type) {
    case Type::integer: return code(std::to_string(v.i));
    case Type::real: return code(keys::format_number(v.d));
    case Type::boolean: return code(v.b ? "true" : "false");
    case Type::enumeration: return code(quote(k.allowed[static_cast<size_t>(v.i)]));
    case Type::string: return code(quote(v.s));
    case Type::path: return v.s.empty() ? "" : code(quote(v.s));
    case Type::real4: {
      std::string r = "[";
      for (size_t i = 0; i < 4; ++i) r += (i ? ", " : "") + keys::format_number(v.r4[i]);
      return code(r + "]");
    }
    case Type::string_list: {
      std::string r = "[";
      for (size_t i = 0; i < v.list.size(); ++i) {
        if (i) r += ", ";
        r += quote(v.list[i]);
      }
      r += "]";
      return code(r);
    }
    default: return "";
  }
}

std::string allowed_text(const Key& k) {
  std::string r;
  if (!k.allowed.empty()) {
    const bool quote = k.type != Type::integer;
    for (size_t i = 0; i < k.allowed.size(); ++i)
      r += (i ? ", " : "") + std::string(quote ? "`\"" : "`") + std::string(k.allowed[i]) + (quote ? "\"`" : "`");
  }
  const std::string range = k.range.text();
  if (!range.empty()) r += (r.empty() ? "" : "; ") + range;
  if (k.type == Type::vector) r += (r.empty() ? "" : "; ") + std::string("dimension numbers, finite");
  if (k.type == Type::bool_vector) r += (r.empty() ? "" : "; ") + std::string("dimension booleans");
  if (k.type == Type::real && range.empty()) r = "finite";
  return r;
}

const char* field_description(std::string_view f) {
  if (f == "acceleration") return "3 components: the particle's acceleration in the last step [m/s²]";
  if (f == "density_error") return "(ρ − ρ0) / ρ0";
  if (f == "neighbours") return "number of neighbours inside the support radius";
  if (f == "active") return "1 while the particle is in the domain, 0 once it has left (frozen where it crossed, "
                            "counted in log.csv)";
  return "";
}

}  // namespace

std::string scene_reference_markdown() {
  std::ostringstream o;
  o << "# Scene file reference\n\n"
       "A scene is a TOML file in SI units (metres, seconds, kilograms). `vksph check SCENE.toml` validates it "
       "and prints the plan; `vksph run SCENE.toml` runs it; `vksph run` without a scene runs the built-in "
       "default scene (a copy is `default.toml`). Every key below can be overridden on the command line with "
       "`--set dotted.key=VALUE`. A mistake is reported as one line with the file, line and column, for "
       "example `scenes/x.toml:12:9: error: fluid.spacing must be > 0 (got -0.01)`, with a \"did you mean\" "
       "for misspelt keys and values.\n\n"
       "This page is generated from the loader's key table (`io/scene.cpp`) by "
       "`vksph::io::scene_reference_markdown()`; `test_scene` fails when it is out of date and writes the "
       "current text to `BUILD_DIR/scenes_README.md` to copy here. Edit the table, not this page.\n\n";

  o << "## Example scenes\n\n"
       "| file | what it shows | compared with |\n"
       "| --- | --- | --- |\n"
       "| `default.toml` | small 3D dam break, the built-in default (seconds on a CPU) | nothing "
       "quantitative |\n"
       "| `dam_break_2d.toml` | 2D collapse of a water column (L = 0.146 m, height 2L) | Martin & Moyce 1952 "
       "surge front |\n"
       "| `dam_break_3d.toml` | 3D dam break in a long tank | qualitative |\n"
       "| `double_dam_break_3d.toml` | two columns colliding over an obstacle | qualitative |\n"
       "| `hydrostatic_tank_2d.toml` | water at rest in a tank | p = ρ0 g depth |\n"
       "| `droplet_3d.toml` | a box of water pulling itself into a 1 cm drop, no gravity | the n = 2 "
       "oscillation period (Rayleigh), measured by tests/validation/test_surface_tension_drop.cpp |\n"
       "| `taylor_green_2d.toml` | decaying periodic vortices, Re = 100 | analytic decay exp(−8π²νt/L²) |\n"
       "| `poiseuille_2d.toml` | start-up of channel flow driven by a body force | Morris, Fox & Zhu 1997 "
       "series |\n"
       "| `mesh_obstacle_tank_3d.toml` | a 3D dam break onto a bridge pier, a mesh body (`obstacle_pier.stl`, "
       "made by `tools/dev/make_obstacle_stl.cpp` from VTK's sources), in a tank with an open top | "
       "qualitative |\n"
       "| `piston_wave_tank_2d.toml` | a piston wave maker (a moving body) making waves H = 0.03 m, T = 1 s in "
       "a 4 m flume, two height gauges | linear wave theory for the Biesel stroke (H, wavelength) |\n"
       "| `gate_dam_break_2d.toml` | a dam break released by a gate that a `table` motion lifts "
       "(`gate_dam_break_2d_lift.csv`, 1.5 m/s) | qualitative |\n"
       "| `rotating_paddle_2d.toml` | a blade turning at 3 rad/s in a closed tank (a `rotate` body), its torque "
       "in bodies.csv | qualitative |\n\n";

  o << "## Rules\n\n"
       "- Required: `simulation.dimension`, `simulation.end_time`, `fluid.spacing`, at least one "
       "`[[fluid.box]]` or `[[fluid.sphere]]`, and `domain.min`, `domain.max`.\n"
       "- Vectors have `simulation.dimension` components (z is 0 in 2D). Integers are accepted where floats "
       "are expected; nan and inf are not.\n"
       "- Unknown keys, wrong types, duplicate keys and values outside the ranges below are errors.\n"
       "- Fluid boxes, spheres, obstacle boxes and probe positions lie inside the domain; boxes and the "
       "domain have min < max on every axis.\n"
       "- A `velocity_field` needs `velocity_amplitude` > 0 and no `velocity`; `velocity_amplitude` without "
       "a field is an error.\n"
       "- `pcisph.min_iterations` <= `pcisph.max_iterations`; probe names are unique; a `height` probe needs "
       "gravity; a probe's position is not inside an obstacle box (its face is allowed), a `force` probe's lies "
       "on one wall face of the domain (not a corner, not a periodic axis) or on or in an obstacle box; "
       "`probe.height = \"integrated\"` is for `height` probes only.\n"
       "- A `[[body]]` has a unique name, the keys of its shape (box: min, max; sphere: center, radius; mesh: "
       "file, scale, rotate, translate) and of its motion only; it lies inside the domain and overlaps no other "
       "body. A mesh is a closed surface. A table motion's times increase. Fluid lattice points inside a body "
       "are removed (`vksph check` and `vksph run` say how many).\n"
       "- `fluid.speed_of_sound` = 0 is derived from gravity and the initial speeds; when both are 0 it is an "
       "error.\n"
       "- The resolved scene (every key, defaults filled in) is stored in `run.json` as `scene`, with its "
       "FNV-1a hash as `scene_hash`.\n\n";

  o << "## Command-line overrides\n\n"
       "`--set KEY=VALUE` (repeatable, applied in order before validation). VALUE is read as a TOML value, or "
       "as a bare string when it is not one: `--set fluid.spacing=0.005`, `--set simulation.solver=pcisph`, "
       "`--set 'simulation.solver=\"pcisph\"'`, `--set 'domain.periodic=[true,false]'`. Array-of-table entries "
       "take an index: `--set 'fluid.box[0].max=[0.5,1.0]'`; the index one past the end appends an entry "
       "(`--set 'fluid.box[1]={min=[0,0], max=[0.1,0.1]}'`). An error in an overridden value names the "
       "`--set`.\n\n";

  Scene defaults;
  defaults.fluid.boxes.resize(1);
  defaults.fluid.spheres.resize(1);
  defaults.obstacles.resize(1);
  defaults.probes.resize(1);
  defaults.bodies.resize(1);
  defaults.fluid.meshes.resize(1);
  for (const auto& sec : keys::all_sections()) {
    bool any = false;
    for (const auto& k : keys::all_keys()) any = any || k.section == sec.path;
    if (!any) continue;
    o << "## " << (sec.array ? "[[" : "[") << sec.path << (sec.array ? "]]" : "]") << "\n\n"
      << sec.description << ".\n\n"
      << "| key | type | unit | default | allowed | description |\n"
      << "| --- | --- | --- | --- | --- | --- |\n";
    for (const auto& k : keys::all_keys()) {
      if (k.section != sec.path) continue;
      o << "| `" << k.name << "` | " << type_text(k) << " | " << (k.unit.empty() ? "" : std::string(k.unit))
        << " | " << default_text(k, defaults) << " | " << allowed_text(k) << " | " << k.description << " |\n";
    }
    o << "\n";
  }

  o << "## Output fields\n\n"
       "Every frame has the point arrays `id` (Int64, stable particle id), `velocity` (3 components), "
       "`density` and `pressure`. `output.fields` adds any of:\n\n"
       "| field | array |\n"
       "| --- | --- |\n";
  for (auto f : kOutputFields) o << "| `" << f << "` | " << field_description(f) << " |\n";
  return o.str();
}

}  // namespace vksph::io
