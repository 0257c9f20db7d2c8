// Names -> contact sub-model kernels (the table is laws.def), and Law assembly from names.
#pragma once
#include <string>
#include <vector>

#include "engine/contact/law.h"

namespace spreadlab::contact {

struct LawNames {
  std::string normal = "hertz";
  std::string damping = "viscoelastic_e";
  std::string tangential = "mindlin";
  std::string rolling = "none";
  std::vector<std::string> extras;  // e.g. {"capillary"}
};

// Builds a Law; throws InputError naming the slot, the unknown name and the known names.
Law make_law(const LawNames& names);

// Known names per slot ("normal", "damping", "tangential", "rolling", "extra"), for messages.
std::vector<std::string> known_names(const std::string& slot);
// One-line descriptions ("slot name: formula") of every registered sub-model, for --help.
std::vector<std::string> describe_all();

}  // namespace spreadlab::contact
