# AKMotion "manufacturer default" walk parameters (Table 1 loci), one set for all six primitives and
# every floor. Units as Table 1 (see ak_motion/loci.py, docs/walk_engine.md for each locus's effect).
ak_motion:
  ros__parameters:
    MaxStepLength: 0.04
    MaxStepHeight: 0.02
    MaxSideStepLength: 0.03
    MaxTurnAngle: 0.3
    zmpOffsetX: 0.01
    zmpOffsetY: 0.018
    pLHipRollBacklashCompensator: 2.5
    pRHipRollBacklashCompensator: -2.5
    pHipHeight: 0.225
    pTorsoYOrientation: 5.0
    pShoulderMedian: 1.6
    pShoulderAmplitude: 0.15
    pElbowAmplitude: 1.5
    pElbowMedian: 0.4
    pArmsEnable: 1.0
    LHipYawPitchStiffness: 0.9
    RHipYawPitchStiffness: 0.9
    LKneePitchStiffness: 0.9
    RKneePitchStiffness: 0.9
    LHipRollStiffness: 0.9
    RHipRollStiffness: 0.9
    LHipPitchStiffness: 0.9
    RHipPitchStiffness: 0.9
    LAnkleRollStiffness: 0.9
    RAnkleRollStiffness: 0.9
    LAnklePitchStiffness: 0.9
    RAnklePitchStiffness: 0.9
    LShoulderRollStiffness: 0.5
    RShoulderRollStiffness: 0.5
    LShoulderPitchStiffness: 0.5
    RShoulderPitchStiffness: 0.5
    LElbowYawStiffness: 0.5
    RElbowYawStiffness: 0.5
    LElbowRollStiffness: 0.5
    RElbowRollStiffness: 0.5
    SampleRate: 25
