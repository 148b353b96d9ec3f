#pragma once
// The coarse-graining fields at one point by the straightforward definition, over every
// particle, in double: the independent truth the tests hold coarse_grain to. Granular
// temperature and kinetic stress take the fluctuation v′ = v − velocity(x) literally (two
// passes), where coarse_grain uses the one-pass identity.

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "filters/continuum/coarse_grain.h"

namespace granary::continuum::testing {

struct BruteParticle {
    std::array<double, 3> x{};
    std::array<double, 3> v{};
    double r = 0.0;
    double m = 0.0;
};

struct BruteFields {
    double n = 0.0, rho = 0.0, nu = 0.0;
    std::array<double, 3> momentum{}, velocity{};
    double temperature = 0.0;
    std::array<double, 6> stress{};  // xx yy zz xy xz yz
    bool active = false;             // some particle within the cut-off
};

inline BruteFields brute_force(const std::vector<BruteParticle>& ps, const GaussianKernel& k,
                               const std::array<double, 3>& at) {
    BruteFields f;
    std::vector<double> phi(ps.size(), 0.0);
    for (std::size_t i = 0; i < ps.size(); ++i) {
        double r2 = 0.0;
        for (int a = 0; a < 3; ++a)
            r2 += (at[a] - ps[i].x[a]) * (at[a] - ps[i].x[a]);
        if (r2 >= k.reach() * k.reach())
            continue;
        f.active = true;
        phi[i] = std::exp(-r2 / (2 * k.width * k.width)) / k.normalisation();
        f.n += phi[i];
        f.rho += ps[i].m * phi[i];
        f.nu += 4.0 / 3.0 * std::numbers::pi * std::pow(ps[i].r, 3) * phi[i];
        for (int a = 0; a < 3; ++a)
            f.momentum[a] += ps[i].m * ps[i].v[a] * phi[i];
    }
    if (f.rho <= 0.0)
        return f;
    for (int a = 0; a < 3; ++a)
        f.velocity[a] = f.momentum[a] / f.rho;
    constexpr int kAxes[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
    for (std::size_t i = 0; i < ps.size(); ++i) {
        if (phi[i] == 0.0)
            continue;
        std::array<double, 3> d{};
        for (int a = 0; a < 3; ++a)
            d[a] = ps[i].v[a] - f.velocity[a];
        f.temperature += ps[i].m * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) * phi[i];
        for (int s = 0; s < 6; ++s)
            f.stress[s] += ps[i].m * d[kAxes[s][0]] * d[kAxes[s][1]] * phi[i];
    }
    f.temperature /= 3.0 * f.rho;
    return f;
}

}  // namespace granary::continuum::testing
