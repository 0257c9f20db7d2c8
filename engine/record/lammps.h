// LAMMPS as a second engine for runs too large for one machine (docs/lammps.md).
//   export_lammps_deck: the scene's case as a LAMMPS input deck (GRANULAR + RIGID): the poured
//     bed of spreadlab (from its cache) as a data file, clumps as rigid bodies (fix
//     rigid/small with their union mass, centre of mass and inertia from spreadlab, infile),
//     pair_style granular (hertz/material or jkr, tsuji damping matched to EDEM's beta(e),
//     mindlin), the cylinder base as a union of cylinder regions, the blade as a moving block
//     region (fix wall/gran/region), the end walls, periodic y; dumps of every body's pose and
//     velocity, atoms at the snapshot interval, the blade position (fix print).
//   import_lammps_run: those dumps -> a spreadlab run directory through SpreadingSession's
//     own recorders (layer.csv, flow.csv, wake.csv, profiles, snapshots, summary.json), so the
//     analyses, the window and the renderer work on it unchanged.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "engine/scene/bed.h"
#include "engine/scene/scene.h"

namespace spreadlab::record {

struct LammpsExportOptions {
  int dump_every = 0;  // steps between body dumps (0 = the flow window rounded down, >= 1)
};

// Writes DIR/in.spreadlab, data.spreadlab, bodies.spreadlab, spreadlab-lammps.json (what the
// import needs), scene.toml, and the empty DIR/dump/. Returns the manifest. Makes the bed
// (spreadlab's poured bed, cached) first.
nlohmann::json export_lammps_deck(const scene::Scene& s, const std::string& dir, const LammpsExportOptions& o = {},
                                  const scene::ProgressFn& progress = {});

// Reads DECK/spreadlab-lammps.json, DECK/blade.txt and DECK/dump/bodies.*.txt (dump_dir may be
// the deck or its dump/ folder) and writes a run directory to out_dir. InputError when the
// scene is not the exported one or a dump is unreadable. Returns summary.json.
nlohmann::json import_lammps_run(const scene::Scene& s, const std::string& dump_dir, const std::string& out_dir);

// The restitution coefficient to give LAMMPS's `damping tsuji` so that its damping
// coefficient alpha(e') sqrt(m* k_n) equals EDEM's 2 sqrt(5/6) |beta(e)| sqrt(S_n m*) with
// S_n = 2 E* a = 1.5 k_n (k_n = 4/3 E* a): alpha(e') = sqrt(5) |beta(e)|.
double tsuji_restitution_for_edem(double beta);
// LAMMPS's Tsuji polynomial alpha(e).
double tsuji_alpha(double e);

}  // namespace spreadlab::record
