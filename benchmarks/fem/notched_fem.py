#!/usr/bin/python3
"""FEM reference for the notched specimen (issue 6, validation c).

The cylinder r = 1 mm, l = 5 mm of AISI 304L minus a torus of major radius
1 mm and minor radius 0.5 mm at mid-length (the notch leaves a neck of radius
0.5 mm), 1 V between its end faces (z = 0 at 1 V, z = l at 0 V), adiabatic,
293.15 K at the start, 0.5 ms of Joule heating:

    div(sigma grad u) = 0,
    rho c dT/dt = div(lambda grad T) + sigma |grad u|^2.

The problem is axisymmetric, so it is solved on the half section (r, z) with
the weight 2 pi r, with DOLFINx (Debian's python3-dolfinx, 0.5) on meshes
from gmsh (python3-gmsh): P2 Lagrange for u and T, backward Euler in time,
at several mesh sizes and time steps so that the convergence shows.

Run:    /usr/bin/python3 benchmarks/fem/notched_fem.py      (a minute or two)
Writes: benchmarks/fem/notched_fem.csv           R, centre and maximum temperature per mesh
        benchmarks/fem/notched_fem_profiles.csv  u and T along the axis, finest mesh
The DEM comparison reads those files, so it runs without FEM installed.
"""
import csv
import math
import os
import time

import gmsh
import numpy as np
import ufl
from dolfinx import fem, geometry
from dolfinx.fem.petsc import LinearProblem
from dolfinx.io import gmshio
from mpi4py import MPI

R, L, A = 1e-3, 5e-3, 0.5e-3            # radius, length, notch (torus minor) radius, m
RHO_E, DENSITY, HEAT, LAMBDA = 0.73e-6, 7900.0, 500.0, 15.0
VOLTS, DURATION, THETA0 = 1.0, 0.5e-3, 293.15
HERE = os.path.dirname(os.path.abspath(__file__))


def section_mesh(h):
    """The half section: [0, R] x [0, L] less the disc of radius A at (R, L/2);
    size h, h/4 within A of the notch root."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add("notched")
    occ = gmsh.model.occ
    rect = occ.addRectangle(0, 0, 0, R, L)
    disk = occ.addDisk(R, L / 2, 0, A, A)
    occ.cut([(2, rect)], [(2, disk)])
    occ.synchronize()
    gmsh.model.addPhysicalGroup(2, [t for _, t in gmsh.model.getEntities(2)], 1)
    bottom, top = [], []
    for dim, tag in gmsh.model.getEntities(1):
        z = occ.getCenterOfMass(dim, tag)[1]
        if abs(z) < 1e-12:
            bottom.append(tag)
        elif abs(z - L) < 1e-12:
            top.append(tag)
    gmsh.model.addPhysicalGroup(1, bottom, 1)
    gmsh.model.addPhysicalGroup(1, top, 2)
    root = occ.addPoint(R - A, L / 2, 0)
    occ.synchronize()
    dist = gmsh.model.mesh.field.add("Distance")
    gmsh.model.mesh.field.setNumbers(dist, "PointsList", [root])
    thr = gmsh.model.mesh.field.add("Threshold")
    gmsh.model.mesh.field.setNumber(thr, "InField", dist)
    gmsh.model.mesh.field.setNumber(thr, "SizeMin", h / 4)
    gmsh.model.mesh.field.setNumber(thr, "SizeMax", h)
    gmsh.model.mesh.field.setNumber(thr, "DistMin", 0.1 * A)
    gmsh.model.mesh.field.setNumber(thr, "DistMax", A)
    gmsh.model.mesh.field.setAsBackgroundMesh(thr)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.model.mesh.generate(2)
    msh, _, facets = gmshio.model_to_mesh(gmsh.model, MPI.COMM_WORLD, 0, gdim=2)
    gmsh.finalize()
    return msh, facets


def evaluate(msh, f, points):
    """f at points (N x 3 array); a point outside the mesh is an error."""
    tree = geometry.BoundingBoxTree(msh, msh.topology.dim)
    candidates = geometry.compute_collisions(tree, points)
    cells = geometry.compute_colliding_cells(msh, candidates, points)
    chosen = []
    for k, p in enumerate(points):
        links = cells.links(k)
        if len(links) == 0:
            raise RuntimeError(f"point {p} is outside the mesh")
        chosen.append(links[0])
    return np.asarray(f.eval(points, np.array(chosen, dtype=np.int32))).reshape(len(points), -1)[:, 0]


def solve(h, steps):
    start = time.time()
    msh, facets = section_mesh(h)
    r = ufl.SpatialCoordinate(msh)[0]
    V = fem.FunctionSpace(msh, ("Lagrange", 2))
    sigma = 1.0 / RHO_E

    def dirichlet(tag, value):
        dofs = fem.locate_dofs_topological(V, 1, facets.find(tag))
        return fem.dirichletbc(fem.Constant(msh, value), dofs, V)

    # Potential.
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    a = sigma * ufl.inner(ufl.grad(u), ufl.grad(v)) * r * ufl.dx
    rhs = fem.Constant(msh, 0.0) * v * r * ufl.dx
    potential = LinearProblem(a, rhs, bcs=[dirichlet(1, VOLTS), dirichlet(2, 0.0)],
                              petsc_options={"ksp_type": "preonly", "pc_type": "lu"}).solve()
    q = sigma * ufl.inner(ufl.grad(potential), ufl.grad(potential))  # W/m^3
    power = 2 * math.pi * msh.comm.allreduce(fem.assemble_scalar(fem.form(q * r * ufl.dx)), op=MPI.SUM)
    resistance = VOLTS ** 2 / power

    # Temperature: backward Euler, adiabatic.
    T_old = fem.Function(V)
    T_old.x.array[:] = THETA0
    T, w = ufl.TrialFunction(V), ufl.TestFunction(V)
    dt = DURATION / steps
    rho_c = DENSITY * HEAT
    a_t = (rho_c / dt * T * w + LAMBDA * ufl.inner(ufl.grad(T), ufl.grad(w))) * r * ufl.dx
    l_t = (rho_c / dt * T_old + q) * w * r * ufl.dx
    problem = LinearProblem(a_t, l_t, bcs=[], petsc_options={"ksp_type": "preonly", "pc_type": "lu"})
    for _ in range(steps):
        T_new = problem.solve()
        T_old.x.array[:] = T_new.x.array
    centre = evaluate(msh, T_old, np.array([[0.0, L / 2, 0.0]]))[0]
    hottest = float(T_old.x.array.max())
    return {"h": h, "steps": steps, "cells": msh.topology.index_map(2).size_local, "dofs": V.dofmap.index_map.size_local,
            "resistance": resistance, "centre": centre, "max": hottest, "seconds": time.time() - start,
            "mesh": msh, "u": potential, "T": T_old}


def main():
    rows = []
    print(f"{'h mm':>8} {'steps':>6} {'cells':>8} {'R ohm':>14} {'T centre K':>12} {'T max K':>12} {'s':>7}")
    runs = [(0.2e-3, 50), (0.1e-3, 50), (0.05e-3, 50), (0.025e-3, 50), (0.025e-3, 100), (0.0125e-3, 100)]
    last = None
    for h, steps in runs:
        out = solve(h, steps)
        print(f"{1e3 * h:8.4f} {steps:6d} {out['cells']:8d} {out['resistance']:14.8e} {out['centre']:12.5f} "
              f"{out['max']:12.5f} {out['seconds']:7.1f}", flush=True)
        rows.append(out)
        last = out
    with open(os.path.join(HERE, "notched_fem.csv"), "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(["h_m", "steps", "cells", "dofs", "resistance_ohm", "centre_K", "max_K", "seconds"])
        for o in rows:
            writer.writerow([o["h"], o["steps"], o["cells"], o["dofs"], repr(o["resistance"]), repr(o["centre"]),
                             repr(o["max"]), round(o["seconds"], 2)])
    z = np.linspace(0, L, 101)
    axis = np.column_stack([np.zeros_like(z), z, np.zeros_like(z)])
    u = evaluate(last["mesh"], last["u"], axis)
    T = evaluate(last["mesh"], last["T"], axis)
    with open(os.path.join(HERE, "notched_fem_profiles.csv"), "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(["z_m", "potential_V", "temperature_K"])
        for row in zip(z, u, T):
            writer.writerow([repr(float(x)) for x in row])


if __name__ == "__main__":
    main()
