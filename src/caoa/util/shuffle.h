// A seeded Fisher-Yates shuffle on caoa::Rng: the same generator state gives the same order on
// every platform (std::shuffle's draws are implementation-defined).
//
//   Rng rng(DeriveSeed(seed, "loader-shuffle", epoch));
//   Shuffle(&order, &rng);
#pragma once

#include <utility>
#include <vector>

#include "caoa/util/random.h"

namespace caoa {

// From the back: element i - 1 is swapped with a uniform index in [0, i - 1], one draw per
// element (size - 1 draws in all).
template <typename T>
void Shuffle(std::vector<T>* values, Rng* rng) {
  for (size_t i = values->size(); i > 1; --i) {
    std::swap((*values)[i - 1], (*values)[rng->UniformInt(0, static_cast<int>(i) - 1)]);
  }
}

}  // namespace caoa
