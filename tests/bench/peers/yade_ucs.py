# A 2D bonded specimen in YADE (Debian's yade package), timed per particle-step, for the side-by-side
# table of tests/bench/peers/yade_vs_bpm2d.sh. Run: yade -n -x -jT yade_ucs.py N STEPS
#
# The same kind of specimen as bpm2d's biotite UCS (paper Table 2 values): one layer of spheres in a
# 50 x 100 mm rectangle (a jittered triangular lattice whose neighbours overlap slightly), out-of-plane
# motion blocked, cohesive bonds with moments (CohFrictMat, Law2_ScGeom6D_CohFrictPhys_CohesionMoment)
# between every pair touching at the start, two boxes as platens closing at 0.02 m/s each, local
# damping 0.7. Prints one line: "yade particles N threads T steps S ns_per_particle_step X".
import math
import random
import sys
import time

from yade import O
from yade.utils import box, sphere, PWaveTimeStep
from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, CohFrictMat, ForceResetter, Ig2_Box_Sphere_ScGeom6D,
                          Ig2_Sphere_Sphere_ScGeom6D, InsertionSortCollider, InteractionLoop,
                          Ip2_CohFrictMat_CohFrictMat_CohFrictPhys, Law2_ScGeom6D_CohFrictPhys_CohesionMoment,
                          NewtonIntegrator)

n_target = int(sys.argv[1]) if len(sys.argv) > 1 else 12000
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
width, height = 0.050, 0.100
random.seed(1)

O.materials.append(CohFrictMat(young=16.9e9, poisson=0.4, density=3210, frictionAngle=math.atan(0.1),
                               isCohesive=True, normalCohesion=30e6, shearCohesion=30e6,
                               momentRotationLaw=True, label="rock"))
# Triangular lattice: nx per row, rows sqrt(3)/2 * 2R apart, about n_target spheres in width x height.
nx = max(2, round(math.sqrt(n_target * math.sqrt(3) * width / (2 * height))))
r0 = width / (2 * nx)
ny = int(height / (math.sqrt(3) * r0))
for j in range(ny):
    for i in range(nx - (j % 2)):
        x = r0 + 2 * r0 * i + (r0 if j % 2 else 0.0)
        y = r0 + math.sqrt(3) * r0 * j
        b = sphere((x + 0.02 * r0 * (random.random() - 0.5), y, 0.0), r0 * 1.005, material="rock")
        b.state.blockedDOFs = "zXY"  # in-plane translation and rotation about z only
        O.bodies.append(b)
n = len(O.bodies)
ymax = math.sqrt(3) * r0 * (ny - 1) + 2 * r0
bottom = O.bodies.append(box((width / 2, -r0, 0), (width, r0, 10 * r0), fixed=True, material="rock"))
top = O.bodies.append(box((width / 2, ymax + r0, 0), (width, r0, 10 * r0), fixed=True, material="rock"))

O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=1.01, label="bo1"), Bo1_Box_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=1.01, label="ig2"), Ig2_Box_Sphere_ScGeom6D()],
                    [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, setCohesionOnNewContacts=False,
                                                              label="ip2")],
                    [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(always_use_moment_law=True)]),
    NewtonIntegrator(damping=0.7),
]
O.dt = 0.5 * PWaveTimeStep()
O.step()  # bonds every pair touching now
O.engines[1].boundDispatcher.functors[0].aabbEnlargeFactor = 1.0
O.engines[2].geomDispatcher.functors[0].interactionDetectionFactor = 1.0
O.bodies[bottom].state.vel = (0, 0.02, 0)
O.bodies[top].state.vel = (0, -0.02, 0)
O.run(200, True)  # warm up: platens reach the specimen
t0 = time.time()
O.run(steps, True)
sec = time.time() - t0
print("yade particles %d threads %d steps %d ns_per_particle_step %.1f bonds %d"
      % (n, O.numThreads, steps, 1e9 * sec / (steps * n), len(O.interactions)))
