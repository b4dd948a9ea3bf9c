// Block observable canonical form of a MIMO ARX model (Agrawal & Chen 2004, eqs. 11-12).
//
//   z(k+1) = A_p z(k) + B_p u(k),   y(k) = C_p z(k)
//
//         [ alpha_1  I  0 ... 0 ]          [ beta_1 ]
//         [ alpha_2  0  I ... 0 ]          [ beta_2 ]
//   A_p = [   ...          ...  ],   B_p = [  ...   ],   C_p = [ I 0 ... 0 ],
//         [ alpha_p  0  0 ... 0 ]          [ beta_p ]
//
// with q x q blocks: A_p is pq x pq, B_p pq x m, C_p q x pq, D = 0. The first block of z is y(k);
// block j (j >= 2) holds the part of y(k+j-1) already determined by the past. Its input-output
// behaviour equals the ARX recursion exactly (docs/algorithms.md, "Observable canonical form").
#pragma once

#include "vibiso/core/state_space.h"
#include "vibiso/ident/arx.h"

namespace vibiso {

// An output-only (AR) model, m = 0, gives B_p with no columns. Discrete StateSpace (dt = model.dt; a model with dt = 0 gets dt = 1, one sample) with D = 0 and
// empty names. Throws InputError when the model is empty or its blocks have inconsistent shapes.
StateSpace ArxCanonical(const ArxModel& model);

}  // namespace vibiso
