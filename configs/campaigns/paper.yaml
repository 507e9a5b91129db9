# The paper's comparison as one campaign: PID, SMC and FSMCC on the default sinusoid, under the
# nominal plant, a 20 % model mismatch and doubled friction; lockstep runs (deterministic: two
# campaigns give the same table). `rcm-hil campaign configs/campaigns/paper.yaml [--in-process]`.
# Every key is checked strictly (rcm_hil.campaign.spec.CampaignSpec). Units SI.
bench: ../bench.yaml               # every run starts from it; its clock is set to lockstep
# s of bench time per run: two whole periods of the default sinusoid (0.25 Hz), so that the RMS
# figures weigh every phase of the motion alike; the 9 runs finish in a few minutes on a 2-core
# machine over the full bench, in well under one in process.
duration: 8.0
trajectory: {include: ../trajectories/sinusoid.yaml}
controllers:
  - {include: ../controllers/pid.yaml}
  - {include: ../controllers/smc.yaml}
  - {include: ../controllers/fsmcc.yaml}
conditions:
  - name: nominal
  - name: mismatch                 # the plant's links 20 % heavier (mass and inertia tensor)
    plant_inertia_scale: 1.2       # than the controller's nominal model believes
  - name: friction x2              # the plant's Coulomb and viscous friction doubled, every joint
    friction_scale: 2.0
seed: 0                            # run i gets seed i (its faults.seed)
