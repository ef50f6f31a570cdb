"""The Eulerian solver: NOC/TVD central finite volumes with a wet/dry front (Tai, Noelle, Gray & Hutter 2002).

``eulerian.solve(scene, cells)`` integrates the conservative Savage-Hutter equations (NOTES.md)

    h_t + (h u)_xi = 0,
    (h u)_t + (h u^2 + beta h^2/2)_xi = h sin zeta [+ h^2/2 dbeta/dxi] - sgn(u) h R,

``beta = eps K cos zeta``, on a uniform grid over the whole bed and returns a
:class:`savage_hutter.Result`. It never imports the Lagrangian solver.

Numerics (details in the docstrings of :mod:`eulerian._kernels`)
-----------------------------------------------------------------
* ``scheme="nt"``: Nessyahu-Tadmor staggered central scheme, predictor-corrector, as Tai et al.
  (2002) use it; taken in pairs of staggered steps with one dt so that every output lies on the base
  grid. An output time inside a pair is not reached by a shortened pair: the march takes the full pair
  (it does anyway, next) and the output is interpolated linearly in time between the states before and
  after it. A pair's projection onto the staggered grid and back moves volume whatever its length (the
  scheme's numerical diffusion goes as dx^2/dt), so a short pair diffused, and at the outlet sent out
  more than the full pair did (mass_out fell by 3.5e-3 of the volume from one output to the next, F26
  session 6); interpolated, the output is a convex combination of two states of the march: h >= 0,
  volume with outflow conserved, mass_out monotone, the energy no higher than the two states'
  (``info["output_steps"]`` counts these pairs). ``scheme="kt"``: Kurganov-Tadmor semi-discrete central scheme with SSP-RK2 (Heun).
* Limiters ``minmod``, ``vanleer``, ``superbee``, ``mc`` on h and on the velocity (KT) or on the
  conserved variables and fluxes (NT). K = K_act / K_pass per cell by the sign of the limited
  velocity slope (Eq. 13 of HSN89); no earth pressure at all when the scene switches it off.
  NT, in a cell that has not flowed (never faster than the speed friction removes in one pair: at rest,
  creeping, or a release starting slowly): the slope of h is MC's whatever the limiter, and next to a
  margin cell the second-order one-sided slope (:func:`eulerian._kernels.nt_half`, stress_findings.md
  F31). NT's projection onto the staggered grid and back moves volume whatever the velocity; with
  minmod's slope (the smaller one-sided difference) it carried a pile at rest or creeping down its
  thickness gradient by an eighth of the second difference per pair, along the whole flank, and on an
  arc bed its energy rose (0.18 of the released at 16 cells on ``arc-threshold-cap-rear``, 3e-3 now).
  NT's projection back onto the base grid (option ``nt_projection``, session 11): where a slope is limited
  (margins, the mirror's flat wall cell, extrema) the round trip base -> staggered -> base moves volume at
  the rate dx^2/dt of the pair's largest speed (or the speed floor), also in cells at rest or creeping:
  it filled a cap's rear cell at the wall while it slid downslope (F29), spread films into dry cells and
  humps to both sides (F31). With ``"memory"`` (the default; ``"limited"`` is the scheme as it
  was) the second half step's staggered slopes blend the limited slope with the one that gives back the
  base halves the cell was made of, by the local Courant number (``|u| + c`` over the pair's largest
  speed; ``|u|`` alone at a margin and at a cap's rear on the wall): the diffusion goes as the local
  speed, as KT's, and the round trip is the identity where nothing moves
  (:func:`eulerian._kernels.nt_half`; stress_findings.md F29/F31 nt12 addendum).
* ``beta_gradient``: ``"source"`` (default) adds ``h^2/2 dbeta/dxi`` so that the pressure force is
  that of Eq. (3), ``-beta h h_xi``: in KT as ``h_i^2/2 (beta_{i+1} - beta_{i-1})/(2 dx)``, in NT's
  corrector as ``(beta_b - beta_a)/dx (P_a + P_b)/2`` between the two predicted states (P = h^2/2;
  NT's chain-rule predictor already holds beta fixed in a cell). Either way a jump of K where h is
  uniform exerts no force. ``"none"`` is the purely conservative form of Tai et al. (they coincide
  where beta is constant). Across a shock where K jumps the two differ: a non-conservative product has no unique
  jump condition, and the choice is a modelling choice the harness can show.
* Wet/dry margins (:func:`eulerian._kernels._hslope`, ``_wedge``, ``_hfaces``, ``_nt_margin``): at the
  front and the rear h vanishes with a finite slope, a kink that a limiter comparing the differences
  on its two sides clips (minmod: to the smaller one, a first-order flattening there; the wet edge
  ran 12-19 cells ahead of the exact front of the parabolic cap and the L1 order stayed at
  1.36 / 1.17 for kt / nt). A cell counts as outside the pile where ``h <= h_front``. The margin cell
  (an outside neighbour on one side) and the cell next to it take the one-sided difference on their
  inner side instead, bounded only so that the face values stay within the neighbouring averages
  (``|s| <= 2 h`` towards the outside: face value >= 0). A margin cell holding less than half its
  inner neighbour's slope is partly filled: its h is a sub-cell wedge, the inner profile continued
  to the margin, with face value ``sqrt(2 h s)`` at its inner face and 0 outside (KT), or its half
  volumes and centre value (NT: no flux at the centre of a cell whose wedge ends before it). A
  linear margin is reconstructed exactly wherever it lies in its cell, and a draining rear cell
  empties in finite time instead of exponentially (which left a film behind the rear). The rule is
  the same for every limiter (inside the pile the limiter is the one asked for). KT bounds the
  volume leaving a cell in a stage by its content (the wedge holds more at its face than a linear
  profile: its outgoing mass flux and the advective part of its momentum flux are scaled, a flux
  leaves one cell so this is conservative; it does not act where the reconstruction is linear);
  NT's positivity factor scales the advective momentum flux with the volume. Measured over 100-400
  cells, minmod: cap L1 order 1.86 (kt), 1.81 (nt).
* The wall at xi = 0 (:func:`eulerian._kernels._wall_slope`, ``_wall_wedge``; stress_findings.md F29):
  the ghosts mirror h, whose even image has a kink at the wall wherever ``h_xi != 0`` there, so the
  limiter makes the wall cell flat. Where h rises away from the wall that cell holds its volume too
  close to the wall: KT's diffusion at its inner face moved volume into it, upslope, and the wall
  face carried ``beta h_0^2/2`` against a cap's margin on it (F23). There, and only there, KT's
  reconstruction and its static test of the held cells give the wall cell its inner
  difference (``<= 2 h_0``: wall face >= 0) and its image the mirrored slope (even across the wall:
  no mass flux), a partly filled wall cell the margin wedge. A linear h at the wall is reconstructed
  exactly. Where h falls away from the wall (behind a shock reflected there) the wall cell stays flat
  (a one-sided slope would overshoot). NT's projection keeps the flat wall cell (it moves 9/64 of
  ``h_xi dx^2`` per pair into it for a linear h): the same rules there, with the first staggered
  cell's, let rears leave the wall that NT held, and NT's coarse meshes then roughened the piles where
  they turn back (a fuzz failure; F29 wall8 addendum).
* Positivity: the reconstructions keep the face thicknesses between neighbouring cell values (and
  >= 0), so h >= 0 under the CFL condition (any round-off negative is clipped and its volume
  reported in ``info["mass_clipped"]``). Velocity ``u = q/h`` where ``h >= h_dry`` and ``2 h q/(h^2 + h_dry^2)``
  below; cells with ``h <= h_dry`` (default 1e-8 H) carry no momentum. The step is
  ``cfl dx / max(|u| + sqrt(beta h))`` over the active window only (dry and frozen cells do not
  limit it). Front and rear: where h crosses ``h_front`` (default 1e-4 H), linearly interpolated
  between cell centres (sub-cell).
* KT, the second stage's CFL check (step rejection, stress_findings.md F21): SSP-RK2's second stage
  runs with the first stage's dt on the first stage's state, whose wave speeds can exceed those of
  the step's start by far: where the first stage nearly empties a margin cell (its sub-cell wedge
  holds the volume at the inner face, so the volume leaves) its momentum keeps the gravity source of
  the whole start mass, and q1/h1 is large. A step whose second stage has ``a2 dt > KT_CFL_MAX dx``
  (``a2`` the largest face wave speed of the stage, taken in its reconstruction pass at no cost;
  ``KT_CFL_MAX = 1``, the CFL condition of the three-cell stencil, Clawpack's ``cfl_max``) is rejected
  and retried with ``dt = cfl dx / a2``, at most 8 times (``info["steps_rejected"]``). Not the bound
  1/2 of a forward-Euler stage's positivity: the volume bound of the stage (above) already keeps h
  >= 0, and 1/2 rejected 4-14 % of the steps of the case below (16-256 cells; with 1: 0-5 steps),
  left films of ~1e-6 of the volume moving upslope at up to 0.47 there, and changed the bundled dam
  break (100, 400 cells) and pluss87 (400 cells; stop time 9.286 -> 9.237). An output inside a step
  is a shortened copy checked the same way (a shorter step can leave a nearly empty cell that the
  full one emptied: u = -56 in an output without the check), reached by shorter checked steps of the
  copy if need be; the march's steps are decided on their full length, so the run does not depend
  on its output times. The case (a pressureless box on a
  frictionless arc, 16 cells): the second stage ran at a CFL number of 4.9 and threw the rear margin
  upslope (u = -1.25), the energy rose by 1.29e-2 of that in motion; with the check 3.1e-3 and u >= 0
  (64 cells: a rejected second stage at CFL 1.7e4, u = -3.9 before). pluss87, cap_plane,
  dambreak_plane and shock_plane at 100 and 400 cells never trigger it (bit-identical). NT's pair of staggered steps also takes one dt (from the
  base state's speeds) for both halves; it is not checked this way (its predicted velocities are
  bounded by twice the step's a_max; this case: 2.2e-3 at 16 cells, no u < 0); its draining cells
  have the speed bound of the next item (F22).
* NT, the speed bound of a pair: a cell that loses more than half its volume in a pair keeps the
  momentum the sources gave its start volume (gravity on all of it); on what is left that can be a
  spurious speed (stress_findings.md F22: without earth pressure, an output state held a film of h 1e-8
  at u = 9580). A film next to a thick moving cell can also take from the pair's projection a momentum
  out of all proportion to its volume without draining (F30: h 5.8e-8 at u = 1.2e4 after a pair that
  took it from 9.8e-8; the next pairs then ran at dt ~ 1e-6). Every cell's speed is bounded by ``2 a_max + 2 dt (1 + mu)``, twice the pair's largest wave speed (the
  dry-front speed u + 2c) plus what gravity and friction add (mu the friction coefficient; with Eq. 20
  the sum of its front and rear values, an upper bound); the momentum removed is
  ``info["momentum_capped"]`` (measured: 3e-7 and 1e-10 of a peak momentum 1.9 on cap_plane at 100 and
  400 cells, 0 on pluss87). Where the bound does not act the run is bit for bit the same (session 6,
  the bound on every cell, not only the draining ones: the stress scenes at 16 and 64 cells and pluss87
  at 100 cells are unchanged except counter_slope, whose front moves by 5e-4 / 3e-4 at 16 / 64 cells,
  momentum capped 2.6e-7 / 1.1e-7 against 7.4e-8 / 4.0e-8).
* NT, body forces (stress_findings.md F26): gravity and the basal resistance (per unit mass, at the
  predicted half-time states) act on a volume that moves with the mass. The corrector puts them on the
  staggered cell's own volume averaged over the step, ``hbar = (h_B^n + h_B^{n+1})/2``, so that a
  pair's gravity is exactly ``g sin zeta`` times the mass on a plane; the predictor puts them on the
  predicted volume ``h^{n+1/2}``, so that the predicted velocity gains ``dt/2`` of gravity. What they
  replace (the trapezoid of the two predicted centre values; the start volume ``h^n`` in the
  predictor) is second order where h is smooth, but not where h has a kink or a spike: at a sub-cell
  margin wedge (whose centre value is 0 when the wedge ends before the centre) and where a
  pressureless flow converges into a few cells (a delta-shock-like spike) the corrector put ~2 % too
  little gravity on the pile, so a pile climbing a counter-slope decelerated too slowly and the
  energy rose by 1.3e-2 of that released at 16 cells, 5.1e-3 at 128 (~cells^-0.45: the spike
  sharpens with the mesh); now 1.1e-3, 1.8e-4, 3.9e-5, 1.0e-5 at 16, 32, 64, 128. And at a draining
  margin (``h^{n+1/2}`` well below ``h^n``) the predicted velocity ``u + dt/2 g h^n/h^{n+1/2}``
  carried the mass out of a staggered cell faster than gravity had accelerated it, which left the
  nearly emptied cell a spurious momentum (films behind the rear at |u| ~ 2-5). Friction acts on
  the same volume as gravity, so that a layer where they balance stays balanced (the shock test).
  Every NT run changes (KT is untouched): pluss87 front +7.0e-3 / +9e-5 L at 100 / 400 cells
  (Lagrangian 11.45 L); the parabolic cap's total L1 error falls by 1.8-2.6x at 25-400 cells
  (minmod; the margins' by ~2.8x, the core's is about the same, now exactly second order).
* K switch (Eq. 13, option ``k_slope``): by the sign of a velocity difference across the cell;
  where ``|du/dxi| <= strain_min`` (default 1e-3) the flow counts as not deforming and K = K_act (as
  at du/dxi = 0). Without this dead band round-off or near-rest noise flips K between neighbouring
  cells and the pressure jumps keep the noise alive (a uniform flow is no longer uniform). Which
  difference: ``"central"`` ``(u_{i+1} - u_{i-1})/2`` (one-sided next to a cell thinner than
  ``h_front``), as the Lagrangian scheme takes du/dxi at its nodes; or ``"limited"``, the TVD-limited
  velocity slope of the reconstruction, which is 0 at every local extremum of u and so puts K_act
  on every such cell whatever the trend of the flow. Eq. (13) is ill-conditioned where the flow is
  nearly rigid (K jumps by K_pass / K_act = 4.3 on pluss87 where du/dxi changes sign), and the
  runout depends on this choice: pluss87, NT, minmod, 400 cells, front 11.327 L limited / 11.436 L
  central (Lagrangian 11.45 L); the point behind which 99 % of the deposit lies 11.039 / 11.124 L
  (Lagrangian 11.136 L). Defaults: ``"central"`` for NT (it also brings the slow_start stress case to
  rest), ``"limited"`` for KT: with central K the KT deposits kept an odd-even velocity mode and did
  not come to rest (slow_start, counter_slope, drag_thin_margins at 16 cells; stress_findings.md
  F17; since the rule below they do, but the default stays). The harness shows what the choice
  changes (``python -m comparisons.runout``, variants).
  KT, a deposit coming to rest: a compression selects K_pass only where the cell or a neighbour
  moves faster than friction stops within one cell (``u^2 > 2 dx R/h``, R/h the basal resistance at
  rest); a slower neighbourhood takes K as at rest (K_act). Such a neighbourhood stops before it
  has moved by one cell, so the sign of its velocity differences is grid-scale noise of the
  stopping, not a resolved deformation. Without the rule the fine meshes never came to rest
  (pluss87 from ~800 cells on: the deposit's rear slope, held with K_act but not with K_pass, failed
  wherever that noise was compressive, and the failure spread through the deposit as grid-scale
  creep, |u| ~ 3e-2 at t = 100 at 3200 cells; the ``strain_min`` dead band, a strain rate, is far
  below the noise); with it pluss87 rests at t = 9.2 at 400-3200 cells and counter_slope at 16-64
  (stress_findings.md F12). NT (its own K and rest logic) does not use it.
* Friction: the momentum update is ``q_new = coulomb_update(q, drive, h R, dt)`` with the core's
  stopping rule (never reverses motion). KT takes ``coulomb_update_exact``: the same rule, but where
  the drive opposes the motion and exceeds friction and the cell stops within the stage (or the step,
  in the Heun combination) it moves off in the drive's direction for the rest of it, exactly for the
  frozen drive, instead of staying at rest until the next step (stress_findings.md F25: that delayed
  reversal, an error of up to ``(|drive| - h R) dt``, is made at the turning point of a sloshing flow,
  which can sweep over several cells per step; each cell's error depends on where in a step it turned,
  and without earth pressure nothing smooths the grid-scale pattern this leaves in u and h). NT keeps
  ``coulomb_update``. Static regions: a cell is *held* when it is at rest
  (q = 0 exactly) and either its static drive ``-(P_{i+1/2} - P_{i-1/2})/dx + h sin zeta``
  (``P`` the pressure flux of the limited reconstruction at rest) is within ``h R``, or it stayed at
  rest through the last step by the stopping rule; a cell is *frozen* when it and every cell within
  two cells of it are held. A frozen cell keeps h and q bit for bit and no volume crosses its faces
  (KT: the mass flux of those faces is zero; NT: the net transfer through them over the step pair,
  recovered from the cumulative volume, is cancelled and stays with the neighbour), so mass is
  conserved and a deposit held by friction does not creep. The run stops when every cell is frozen
  (``Result.stop_time``). KT: a cell held at the step's start stays exactly at rest through both
  stages (q = 0, no cell balance of the stage can move it) unless a moving neighbour (h > h_rest)
  pushes it beyond friction: the hold test decides, so a state judged held produces no update.
  The cell balance and the face balance are two discretisations of the same static condition and can
  disagree: a deposit can come to rest by the update (every cell thicker than ``h_rest`` stayed at
  rest through the last step) with a face that friction does not hold. Then that face gives way: the
  thickness that brings its gradient to the nearest one static friction holds moves across it
  (conservative, :func:`eulerian._kernels.settle_faces`), and the classification starts again on the
  settled state, without a step (so the run does not depend on its output times). Only a state that
  has come to rest settles (never a release at t = 0, never a flowing one).
* NT, stopping criterion: NT's staggered averaging gives each base cell the mean momentum
  ``(q_a + q_b)/2`` of the two staggered cells it is made of, and the corrector starts a cell at rest
  afresh from its own balance with K = K_act (Eq. 13's value at du/dxi = 0) where only a K nearer
  K_pass holds it. A deposit whose every face the static test holds can therefore keep a stationary
  creep of the pair, u ~ 1e-3 .. 1e-2 with the kinetic energy ~1e-7 of its peak (counter_slope,
  drag_thin_margins and, at 32/64 cells, counter_slope with K = 1 never came to rest; the rear margin of
  a deposit near the critical gradient is the usual place). NT therefore stops a deposit that has come
  to rest up to that creep (:func:`eulerian._kernels._end_game`): when every cell of the active
  window that is not held is a film (``h <= h_rest``) or has flowed and is slower than the speed
  friction removes in one step of the march, ``|u| <= 2 dt R`` (2 dt: the NT pair; R the basal
  resistance per unit mass, ``mu (cos zeta + lambda kappa u^2)``), and every face between two cells
  thicker than ``h_rest`` is in static equilibrium for some K in [K_act, K_pass] (the face test above,
  the criterion the stress suite's equilibrium invariant applies), those cells are stopped where they
  are and the state is final (their volume: ``info["creep_stopped"]``, films ``info["film_stopped"]``).
  The threshold is the stopping rule's own: where a static balance exists, ``coulomb_update`` stops
  such a cell within one step. It is O(dx) at fixed CFL (``dt = cfl dx / a_max``), so the criterion
  tends to "u = 0 and in equilibrium" under refinement, and a cell it stops moved O(dx^2) per step.
  "Has flowed" (once faster than that threshold) keeps a release, or a pile that starts slowly, from
  being declared at rest before it moves. The decision is taken at the start of a step (never in the
  output state computed inside a step), so the run does not depend on its output times.
  Measured (minmod): slow_start, counter_slope (with and without K = 1), drag_thin_margins,
  tai_curved_bed, thick_pile, box_on_chute rest at 16/32/64 cells (the first four and tai at 128 too),
  each run bit for bit the one without the criterion up to the step at which it stops it; pluss87 /
  pluss28 at 100-400 cells: fronts within 1e-5 L, stop times 0-0.4 earlier, at most 1.7e-4 of
  volume stopped by it (stress_findings.md, F7 NT).
* Both schemes, the same criterion (session 5, F24): KT's rigid held faces (below) do not prevent a
  creep either. At 400 cells KT never came to rest on counter_slope (with and without K = 1),
  slow_start and drag_thin_margins (max |u| 1e-4 .. 4e-2 at t = 100): scattered cells creep at
  ``|u| ~ 1e-4 .. 1e-3`` among cells at rest, and some faces between cells at rest fail the face test
  (excess ~1e-3 per unit mass), so neither the hold nor the criterion above could end the run. The
  criterion therefore applies to KT too, with ``tau = dt`` (one SSP-RK2 step), and its speed part
  alone now stops the creeping cells: when the faces hold, the state is final as before; when some
  face between cells thicker than ``h_rest`` does not, the stopped cells count as having rested
  through the step and the deposit goes to the settle above (no step is taken; the classification
  starts again on the settled state). Measured (minmod, 400 cells, KT): counter_slope rests at 20.6
  (volume stopped 0.41 of the released 2/3: most of the heap was creeping at ``|u| <= dt R``, with a
  mean velocity ~2e-5; its highest point 0.8907 against 0.8914 .. 0.8937 while it crept, t = 21 .. 60),
  counter_slope with K = 1 at 18.4, slow_start at 38.6 (NT: 39.6), drag_thin_margins at 90.8,
  tai_curved_bed at 14.8 (it crept to 40.2 before). Against the runs without it (100 and 400 cells,
  KT and NT; pluss87, tai_curved_bed, variable_friction, box_on_chute, chute60_delta15): the
  deposits' fronts and rears agree within 2e-4 L (most to 1e-6), the stop times are 0-0.25 earlier
  (tai_curved_bed KT 400: 25), and NT's are the same (to the 1e-6 printed) but where the new branch acts
  (tai_curved_bed at 100 / 400 cells: the same front and rear, stop 14.92 -> 14.72 and
  14.80 -> 14.77). With KT's exact reversal (F25, above) the four rest at 20.93, 18.44, 38.86 and
  89.83 (tai_curved_bed 14.81).
* KT, rigid held faces: a wet cell held at the step's start (with a held neighbour: an isolated held
  cell inside a moving region is no static region) is rigid for its faces in both stages: no volume
  leaves it by numerical diffusion (into a moving, a resting or a dry neighbour), and a moving
  neighbour (or one thinner than ``h_rest``) sees it as a wall: the face carries the upwind flux
  ``(h u, h u^2 + beta h^2/2)`` of what the moving side brings in, or only the moving side's own
  pressure when it moves away. A resting, not held neighbour thicker than ``h_rest`` exchanges no
  volume with it and feels the central pressure, as in the static test. One exception, the layer of a
  captured stopping shock (F33): a held cell that has flowed is not rigid at its face to a wet neighbour
  (thicker than ``h_rest``) that has flowed and moves into it; that face takes the central flux ("flowed":
  once faster than the speed friction removes in one step, the stopping criterion's flag). A rigid face
  there gave the held cell all that arrived until the neighbour stopped in turn, and switched its face
  flux at the hold: the shock's phase relative to the grid was locked into the deposit as an odd-even
  staircase. The same holds at its face to a neighbour that has flowed and moves away from it, where
  the central flux carries volume out of the held cell after the neighbour (session 11): a rigid face
  there kept the held cell's volume while its neighbour drained (F33's rear hump, and a deposit held
  from its rear forwards quantized to the steps of the march). Where either cell has not flowed (a
  creeping pile at its static threshold, a dry cell wetted by the first stage) the face stays rigid.
  At the shock layer's face into a held cell, where the central mass flux runs out of the held cell
  against the arriving stream and the diffusion of ``h_R - h_L`` would move volume up the free surface
  (``D = h_R - h_L - dx sin zeta / beta``, the jump over gravity's apparent bed, of the other sign), the
  flux diffuses only the excess of D over static friction, ``D - clip(D, -T, T)`` with ``T = dx R /
  beta`` (``eulerian._kernels._excess_jump``, session 12): there the central diffusion at the speed
  ``|u| + c``, which does not vanish at rest, lifted volume upslope out of a held pile into the
  frictionless rear creeping into it (F29: a stationary state with u != 0 and no mass flux). A stopping
  shock's layer, whose diffusion moves volume down the free surface, keeps the plain diffusion.
  Without the rigid faces the central
  diffusion ``a (h_R - h_L)/2`` lifts volume out of a held deposit onto a margin on a slope steeper
  than delta, from where it slides back: a stationary state of the scheme with zero mass flux but
  u != 0 (slow_start, counter_slope with and without K = 1 and drag_thin_margins never came to rest).
  A held cell must also be in static equilibrium across each face it shares with a wet neighbour at
  rest (h > h_rest, q = 0): ``min_{K in [K_act, K_pass]} |sin zeta - eps K cos zeta (h_{i+1} - h_i)/dx|
  <= R`` at the face (K set-valued at rest, as the lead accepted for F3), so that a step held only by
  the rigid faces is not reported as a deposit at rest. Static friction is a constraint on a static
  region: a cell at rest whose own drive exceeds its friction is still held if the pair it forms
  with a neighbour held on its own is (their common face's pressure cancels) - the thin edge cell of
  a pile held everywhere (tests/stress/test_fuzz.py, the held short cap) is otherwise pushed away by
  its thick neighbour's pressure. The pair extends to a chain (F23): a maximal run of wet cells at
  rest held neither alone nor in a pair, next to wet cells at rest held alone, is held as a whole when
  the block of the run and those adjoining cells (on both sides, up to the first cell that is not held
  alone) satisfies ``|sum d| <= sum R`` (the internal face pressures cancel) and every face of the
  run holds; not when a moving neighbour (h > h_rest) adjoins the run (a run a moving mass pushes is
  that mass's front, not a static region: without this exception counter_slope NT at 100 cells,
  which rests at t = 29.0, never does by t = 100). The case: a cap against the wall on the static
  threshold (fuzz regression wall-threshold-cap), whose wall cell was flat by the mirror (h even), so
  that the wall face carried ``beta h_0^2/2`` and drove the cell beyond its friction, while the
  block of the first three cells held; unheld, NT's staggered averaging moved volume upslope into
  it and KT let it slide for ever. (Since F29's wall rules, above, that cap is held cell by cell; a
  pile's thickness steps still make such blocks.) Cost (measured on shock_plane): the
  mid-height contour of a shock running into held material lags by 0.04-0.23 dx, and the wall cell
  holds 2.5 % too much volume at every resolution: the captured shock leaves a start-up overshoot in
  the cells it stops (3.8 % in the wall cell at t = 0.79 at 50 cells); the wall cell and its neighbour
  are held in the same step, and a held cell next to a held one cannot lose volume, so it is locked in
  (without rigid faces it relaxes to 1.0 % before the cells are held; the wall's mirror flux is not the
  cause: the exact wall pressure gives 2.6 %). The cells behind it are within 0.23 % (with the
  shock-layer faces; 2.2 % before). NT does not have rigid faces (it shares the
  face-equilibrium test of held cells).
* Drag (Eq. 1, only where the scene has it): not part of the stopping rule's R but applied
  implicitly after it, ``u_new + dt (c/eps) u_new |u_new| / max(h, h_dry) = u`` in closed form
  (:func:`eulerian._kernels._drag`): a thin film relaxes to its terminal speed
  ``sqrt(h (sin zeta - mu cos zeta) eps / c)``. (Evaluated explicitly at NT's predicted velocity,
  which the stopping rule had set to 0, the drag vanished: films of h ~ 1e-5 slid at |u| = 11.)
* Active window: each step updates only the span of non-frozen cells. Every cell outside it is
  frozen, and a frozen cell lies two cells or more from anything that moves, farther than the fastest
  wave reaches in one step at CFL <= 1/2 (one cell per stage); so updating every cell
  (``window=False``) gives the same numbers.
* Boundaries: reflective wall at xi = 0; at the grid's end (option ``outlet``) an outflow that
  nothing re-enters (``"outflow"``, the default: zero-gradient while the last cell flows out, dry
  while it flows back), or ``"transmissive"`` (zero-gradient always: the state at the end continues
  beyond it, e.g. a uniform layer flowing in from below, as in the shock test). The volume that leaves
  (net of what enters with ``"transmissive"``) is ``Result.mass_out`` (mass + mass_out is conserved to
  round-off). Why one-way by default (stress_findings.md F20): a finite mass that crosses the end of
  a bed rising there and turns back was fed by the copied ghost state; on a frictionless valley whose
  counter-slope ends the bed, 0.5 of the 0.58 that had left re-entered with the last cell's velocity
  and the energy rose by 11 % of that in motion at every resolution (16 ... 256 cells, both schemes).
  The Lagrangian scheme instead continues the bed beyond its end (``Bed.zeta``); the two agree as long
  as nothing reaches the end.
* Known limitations (measured, see tests/verification/test_eulerian.py): the margin rule assumes
  a linear margin; at a wet/dry rarefaction tip (the dam break, h vanishing quadratically) the
  wedge is shorter than the thin tip, and the h_front contour lags the exact tip by 0.24 / 0.20 L
  (nt / kt) at 400 cells (0.19 / 0.15 without the margin rule), while the 1e-2 contour converges
  faster than without it (0.029 / 0.027 L at 320 cells) and the fan's L1 error is within 6 %. With
  ``beta_gradient="none"`` a slow deposit on the Pluss chutes keeps moving at 100-200 cells and more
  (the conservative form exerts ``h^2/2 dbeta`` on a deposit wherever K differs between cells, K
  flips, the deposit jitters) and does not come to rest before ``t_max``; with the default
  ``"source"`` both schemes come to rest at every resolution tried (up to 400 cells) and agree on the
  run-out within 0.06 L. The run-out depends on the treatment by ~0.7 L (pluss28).
* py-pde: ``CartesianGrid``, ``FieldCollection`` (h, hu), :class:`eulerian.pde_solver.EulerianSolver`
  driven by py-pde's ``Controller``, ``MemoryStorage`` (and ``FileStorage`` when ``storage`` is a path)
  and a progress bar as trackers at the output times. The kernel goes from one output time to the
  next in one call (py-pde's loop runs once per output).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

import savage_hutter as sh

from . import _kernels as K
from .finite_volume import March, Options, build

__all__ = ["solve", "Options"]


_SRC = "eulerian.solve"


def _bad(key: str, reason: str) -> sh.SceneError:
    return sh.SceneError(_SRC, key, reason)


def _check_options(cells, t_end, output_times, scheme, limiter, cfl, beta_gradient, h_dry, h_front,
                   h_rest, strain_min, t_max, dt_out, max_steps) -> None:
    """Every option of :func:`solve` checked; a bad one is a SceneError naming it."""
    if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or cells < 2:
        raise _bad("cells", f"must be an integer >= 2 (cells across the released pile), got {cells!r}")
    if scheme not in K.SCHEMES:
        raise _bad("scheme", f"must be one of {sorted(K.SCHEMES)}, got {scheme!r}")
    if limiter not in K.LIMITERS:
        raise _bad("limiter", f"must be one of {sorted(K.LIMITERS)}, got {limiter!r}")
    if beta_gradient not in K.BETA_GRADIENT:
        raise _bad("beta_gradient", f"must be one of {sorted(K.BETA_GRADIENT)}, got {beta_gradient!r}")
    for key, val, lo, hi in (("cfl", cfl, 0.0, 0.5), ("h_dry", h_dry, 0.0, math.inf),
                             ("h_front", h_front, 0.0, math.inf), ("t_max", t_max, 0.0, math.inf),
                             ("dt_out", dt_out, 0.0, math.inf)):
        if isinstance(val, bool) or not isinstance(val, (int, float)) or not (lo < val <= hi) \
                or not math.isfinite(val):
            raise _bad(key, f"must be a number in ({lo:g}, {hi:g}], got {val!r}")
    if not h_front > h_dry:
        raise _bad("h_front", f"must exceed h_dry = {h_dry:g}, got {h_front:g}")
    if isinstance(h_rest, bool) or not isinstance(h_rest, (int, float)) or not (h_dry <= h_rest <= h_front):
        raise _bad("h_rest", f"must lie in [h_dry, h_front] = [{h_dry:g}, {h_front:g}], got {h_rest!r}")
    if isinstance(strain_min, bool) or not isinstance(strain_min, (int, float)) or not (strain_min >= 0) \
            or not math.isfinite(strain_min):
        raise _bad("strain_min", f"must be a finite number >= 0, got {strain_min!r}")
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise _bad("max_steps", f"must be a positive integer, got {max_steps!r}")
    if t_end is not None and (isinstance(t_end, bool) or not isinstance(t_end, (int, float))
                              or not math.isfinite(t_end) or t_end <= 0):
        raise _bad("t_end", f"must be a positive finite number, got {t_end!r}")
    if output_times is not None:
        try:
            ts = np.asarray(output_times, dtype=float).ravel()
        except (TypeError, ValueError):
            raise _bad("output_times", "must be an array of numbers") from None
        if ts.size == 0:
            raise _bad("output_times", "is empty")
        if not np.all(np.isfinite(ts)):
            raise _bad("output_times", "must be finite")
        if ts[0] < 0:
            raise _bad("output_times", f"must be >= 0, got {ts[0]:g}")
        if np.any(np.diff(ts) <= 0):
            raise _bad("output_times", "must increase strictly")


def _output_times(t_end, output_times, t_max, dt_out):
    if output_times is not None:
        ts = np.asarray(output_times, dtype=float).ravel()
        if t_end is not None:
            ts = ts[ts <= t_end * (1 + 1e-14)]
            if ts.size == 0 or ts[-1] < t_end:
                ts = np.append(ts, t_end)
        return ts, float(ts[-1]), t_end is None and output_times is None
    if t_end is not None:
        return np.linspace(0.0, t_end, 101), float(t_end), False
    n = int(math.ceil(t_max / dt_out))
    return np.arange(n + 1) * dt_out, n * dt_out, True


def solve(scene: sh.Scene | str, cells: int, t_end: float | None = None, output_times=None,
          scheme: str = "nt", limiter: str = "minmod", cfl: float = 0.45, progress: bool = False,
          storage: str | Path | None = None, *, beta_gradient: str = "source", window: bool = True,
          h_dry: float = 1e-8, h_front: float = 1e-4, h_rest: float = 1e-4, strain_min: float = 1e-3,
          k_slope: str | None = None, outlet: str = "outflow", nt_projection: str = "memory",
          specialize: bool = False, t_max: float = 100.0, dt_out: float = 0.1, max_steps: int = 5_000_000) -> sh.Result:
    """Solve the conservative Savage-Hutter equations (Eqs. 2-3 of HSN89, NOTES.md) with NOC/TVD finite volumes.

    Parameters
    ----------
    scene : Scene or str
        The scene (or a bundled name / path).
    cells : int
        Cells across the released pile: ``dx = release length / cells``; the grid covers the bed.
    t_end : float, optional
        End time (dimensionless). Default: ``scene.run.t_end``; if that is None too, the run goes on
        until all mass is at rest or ``t_max``.
    output_times : array_like, optional
        Times at which the state is stored, each exactly: KT takes a shortened copy of the step
        that passes it, NT interpolates linearly in time within the pair that passes it (module
        docstring); the march itself never depends on them. Default: 101 times over [0, t_end], or
        every ``dt_out`` when running to rest.
    scheme : {"nt", "kt"}
    limiter : {"minmod", "vanleer", "superbee", "mc"}
    cfl : float
        Courant number, in (0, 0.5].
    progress : bool
        Show py-pde's progress bar.
    storage : path, optional
        Also write the stored states (h, hu) to this HDF5 file (py-pde ``FileStorage``).
    beta_gradient : {"source", "none"}
        Treatment of ``h^2/2 dbeta/dxi`` (see the module docstring).
    window : bool
        Update only the active window (default) or every cell (same result; for tests).
    h_dry, h_front : float
        Dry threshold and front/rear threshold (units of H); below ``h_front`` a cell counts as outside
        the pile for the wet/dry margin reconstruction.
    h_rest : float
        Rest threshold (units of H): the run is at rest when nothing thicker moves; a thinner film
        still moving then is stopped where it is (its volume is ``info["film_stopped"]``).
    strain_min : float
        Strain-rate threshold of the K switch: K = K_act where ``|du/dxi| <= strain_min``.
    k_slope : {"central", "limited"}, optional
        Which velocity difference's sign selects K (Eq. 13): the central difference
        ``(u_{i+1} - u_{i-1})/2`` or the TVD-limited slope (0, hence K_act, at every local extremum of
        u). Default: ``"central"`` for NT, ``"limited"`` for KT (see the module docstring, "K switch").
    outlet : {"outflow", "transmissive"}
        The lower end of the grid: ``"outflow"`` (default), what crosses it has left the bed and nothing
        re-enters; ``"transmissive"``, the state at the end continues beyond it (a uniform layer that
        flows in from below, as in the shock test). See the module docstring, "Boundaries".
    nt_projection : {"memory", "limited"}
        NT only: how the pair's second half step projects the staggered cells back onto the base grid.
        ``"memory"`` (default): its slopes blend the limited slope with the one that gives back the base
        cells' halves, by the local Courant number, so NT's numerical diffusion goes as the local speed
        and a pile at rest or creeping keeps its volume where it is (``eulerian._kernels.nt_half``;
        stress_findings.md F29/F31, nt12 addendum). ``"limited"``: the limited slope, the scheme before
        session 11 (its diffusion goes as dx^2/dt wherever a slope is limited).
    specialize : bool
        Compile the march for this scene's combination of scheme, limiter and effects, with every
        effect test a compile-time constant (``eulerian._kernels.advance_for``): KT about 20-30 %
        faster (benchmarks/bench_eulerian.py), the same results bit for bit, at the price of one
        compile of 10-15 s per combination (cached on disk, like the generic kernel). Worth it for
        long or repeated runs of one scene.
    t_max, dt_out : float
        Safe maximum time and output spacing when running until rest.
    max_steps : int
        Step limit (:class:`savage_hutter.SolverError` beyond). A step collapsing below
        ``1e-6 cfl dx`` (a wave speed above 1e6 sqrt(g L): a blow-up) is a SolverError too.

    Returns
    -------
    Result
        ``solver = "eulerian"``; x, h, u per output time on the cell centres; ``mass_out`` the volume
        that left the lower end; ``stop_time`` when all mass came to rest. ``info`` holds the step
        count, the cell updates and the window's saving, the options and the effects, and the volumes
        stopped where they were when the run came to rest (``film_stopped``: films thinner than
        ``h_rest``; ``creep_stopped``: NT's stopping criterion, see the module docstring) and the
        KT steps rejected by the second stage's CFL check (``steps_rejected``).

    Raises
    ------
    SceneError
        For a bad option (its key names the option).
    SolverError
        On a non-finite value (with time and place), a collapsing step or the step limit.
    """
    from pde import FileStorage, MemoryStorage
    from pde.solvers import Controller
    from pde.trackers import ProgressTracker
    from pde.trackers.interrupts import FixedInterrupts
    from pde.trackers.trackers import CallbackTracker

    from .pde_solver import EulerianSolver, make_grid, make_state

    wall0 = time.perf_counter()
    if isinstance(scene, (str, Path)):
        scene = sh.load_scene(scene)
    _check_options(cells, t_end, output_times, scheme, limiter, cfl, beta_gradient, h_dry, h_front,
                   h_rest, strain_min, t_max, dt_out, max_steps)
    if k_slope is not None and k_slope not in K.K_SLOPES:
        raise _bad("k_slope", f"must be one of {sorted(K.K_SLOPES)}, got {k_slope!r}")
    if not isinstance(outlet, str) or outlet not in K.OUTLETS:
        raise _bad("outlet", f"must be one of {sorted(K.OUTLETS)}, got {outlet!r}")
    if not isinstance(nt_projection, str) or nt_projection not in K.NT_PROJECTIONS:
        raise _bad("nt_projection", f"must be one of {sorted(K.NT_PROJECTIONS)}, got {nt_projection!r}")
    if not isinstance(specialize, (bool, np.bool_)):
        raise _bad("specialize", f"must be True or False, got {specialize!r}")
    opts = Options(scheme=scheme, limiter=limiter, cfl=cfl, beta_gradient=beta_gradient, window=window,
                   h_dry=h_dry, h_front=h_front, max_steps=max_steps, strain_min=strain_min, h_rest=h_rest,
                   k_slope=k_slope, outlet=outlet, nt_projection=nt_projection)
    if t_end is None:
        t_end = scene.run.t_end
    times, t_final, to_rest = _output_times(t_end, output_times, t_max, dt_out)
    if t_final <= 0.0:
        raise _bad("output_times", "nothing to do: the last output time is 0")

    setup = build(scene, cells, opts)
    march = March(setup, specialize=bool(specialize))
    grid = make_grid(setup)
    g, n = K.G, setup.n
    state = make_state(grid, march.h[g:g + n].copy(), march.q[g:g + n].copy())
    solver = EulerianSolver(march, finish_at_rest=to_rest)

    mem = MemoryStorage()
    mass_out: list[tuple[float, float]] = []
    trackers = [mem.tracker(FixedInterrupts(times)),
                CallbackTracker(lambda s, t: mass_out.append((t, march.mass_out)), FixedInterrupts(times))]
    fstore = None
    if storage is not None:
        fstore = FileStorage(storage, info={"scene": scene.name, "cells": int(cells), "scheme": scheme,
                                            "limiter": limiter}, write_mode="truncate")
        trackers.append(fstore.tracker(FixedInterrupts(times)))
    if progress:
        trackers.append(ProgressTracker(FixedInterrupts(times)))
    controller = Controller(solver, t_range=(0.0, t_final), tracker=trackers)
    try:
        controller.run(state)
    finally:
        if fstore is not None:
            fstore.close()

    t = np.asarray(mem.times, dtype=float)
    data = np.asarray(mem.data, dtype=float)  # (n_t, 2, n)
    hh = data[:, 0, :].copy()
    qq = data[:, 1, :]
    uu = march.velocity(hh, qq)
    rf = np.array([march.margins(hh[k]) for k in range(t.size)]).reshape(-1, 2)
    mass = hh.sum(axis=1) * setup.dx
    mo = np.array([m for _, m in mass_out][: t.size])
    x = np.broadcast_to(setup.x, hh.shape).copy()
    steps = march.steps
    info = {
        "scheme": scheme, "limiter": limiter, "cfl": cfl, "beta_gradient": beta_gradient,
        "window": window, "h_dry": h_dry, "h_front": h_front, "h_rest": h_rest, "strain_min": strain_min,
        "k_slope": opts.k_slope_used, "outlet": outlet, "nt_projection": nt_projection,
        "specialize": bool(specialize),
        "dx": setup.dx, "n_cells_grid": n, "grid_length": setup.length,
        "steps": steps,
        "output_steps": int(march.ist[K.ST_PARTIAL]),
        "steps_rejected": int(march.ist[K.ST_REJECTED]),
        "cell_updates": march.cell_updates,
        "window_fraction": march.cell_updates / max(1, steps * n),
        "mass_clipped": float(march.fst[K.ST_CLIPPED]),
        "film_stopped": float(march.fst[K.ST_FILM]),
        "creep_stopped": float(march.fst[K.ST_CREEP]),
        "momentum_capped": float(march.fst[K.ST_CAPPED]),
        "mass_initial": march.mass0,
        "effects": [e.describe() for e in setup.effects],
        "stop_reason": controller.info.get("stop_reason"),
        "ran_to_rest": to_rest,
    }
    return sh.Result(t=t, x=x, h=hh, u=uu, front=rf[:, 1], rear=rf[:, 0], mass=mass,
                     seconds=time.perf_counter() - wall0, solver="eulerian", cells=int(cells),
                     stop_time=march.stop_time, mass_out=mo, info=info)
