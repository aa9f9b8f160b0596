// SPH smoothing kernels on the host (double precision): normalisations for the shaders, the CPU
// oracle of the tests, and the lattice sums that calibrate the particle mass.
#pragma once

#include "engine/scene.h"

namespace vksph {

struct KernelConstants {
  double support = 0.0;   // H [m]; smoothing length h = H / 2
  double norm = 0.0;      // W normalisation
  double grad_norm = 0.0; // dW/dr normalisation
  double lap_norm = 0.0;  // Laplacian of the Muller 2003 viscosity kernel
};

// Cubic spline (Monaghan 1992): sigma = 1/(pi h^3) in 3D, 10/(7 pi h^2) in 2D.
// Wendland C2 (Dehnen & Aly 2012): 21/(2 pi H^3) in 3D, 7/(pi H^2) in 2D.
// Muller 2003: poly6 315/(64 pi H^9) | 4/(pi H^8); spiky gradient 45/(pi H^6) | 30/(pi H^5);
// viscosity Laplacian 45/(pi H^6) | 40/(pi H^5).
KernelConstants kernel_constants(Kernel k, int dimension, double support);

double kernel_w(Kernel k, const KernelConstants& c, double r);
double kernel_dw(Kernel k, const KernelConstants& c, double r);  // dW/dr <= 0
double kernel_lap_visc(const KernelConstants& c, double r);

// Sum of W over an infinite lattice of the given spacing around one of its points (self included).
double lattice_kernel_sum(Kernel k, const KernelConstants& c, int dimension, double spacing);

}  // namespace vksph
