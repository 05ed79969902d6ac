#include "dem_options.hpp"

#include <string>

namespace forcescape::cli {

dem::DetectOptions parse_detect_options(const Args& a) {
  dem::DetectOptions det;
  const std::string fm = a.get_or("force-model", "linear");
  if (fm == "linear") det.model = dem::ForceModel::linear;
  else if (fm == "hertz") det.model = dem::ForceModel::hertz;
  else throw UsageError("--force-model must be linear or hertz");
  det.kn = a.get_double("kn", 1);
  det.gamma_n = a.get_double("gamma-n", 0);
  det.density = a.get_double("density", 1);
  return det;
}

void refuse_without_detect(const Args& a, bool detect, std::initializer_list<const char*> names) {
  if (detect) return;
  for (const char* n : names)
    if (a.has(n))
      throw UsageError(std::string("--") + n +
                       " sets the force model of --detect-contacts, which is not given: the forces come from "
                       "the contact file; drop --" + n + " or add --detect-contacts (and drop --contacts)");
}

}  // namespace forcescape::cli
