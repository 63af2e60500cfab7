# A one-exercise rehabilitation session for the execution tests: the robot shows a pose,
# checks it, and corrects it (point at the wrong arm) before giving up on it.
id: mini_rehab
title: Mini rehabilitation
languages: [en]
behaviors:
  demonstrate: {command: demonstrate_pose, description: "Show the pose."}
  point: {command: point_at_arm, description: "Point at the wrong arm."}
components:
  - id: hello
    acts:
      - say: "Hello! Let us move our arms."
  - id: arms_up
    acts:
      - do: "Raise both arms, like me."
        behavior: demonstrate
        answer:
          type: pose
          required: correct
          points: 1
          pose:
            left: {shoulder_pitch: -90}
            right: {shoulder_pitch: -90}
            hold_s: 3
        hint: {say: {en: "Look at this arm. Raise it a bit more."}, behavior: point}
  - id: bye
    acts:
      - say: "Well done, goodbye!"
