# The 15 household objects of the seed experiment (Table I), as simulator bodies.
#
# Sizes come from the published W x H x D (cm), read as x (W), z (H, vertical) and y (D) unless
# the object's note says it lies or stands otherwise. Masses, friction coefficients (against the
# finger pads and the table) and near-infrared reflectivity (0..1, what the time-of-flight camera
# sees) are not published: they are estimates for a kitchen item of that material, chosen so the
# hard cases stay hard (the flat shower-gel bottle is slippery and heavy for its width, the blue
# cup is dark for the camera, the paper cup is light enough to knock over).
objects:
  - name: tape_roll
    shape: { cylinder: { radius: 0.025, height: 0.04 } }
    mass: 0.08
    friction: 0.6
    reflectivity: 0.6
    colour: [205, 190, 140]
  - name: white_porcelain_cup
    shape:
      compound:
        - { shape: { cylinder: { radius: 0.03, height: 0.06 } }, position: [0.0, 0.0, 0.03] }
        - { shape: { box: { size: [0.012, 0.008, 0.035] } }, position: [0.036, 0.0, 0.032] }
    mass: 0.22
    friction: 0.45
    reflectivity: 0.9
    colour: [240, 240, 235]
  - name: blue_porcelain_cup
    shape:
      compound:
        - { shape: { cylinder: { radius: 0.03, height: 0.06 } }, position: [0.0, 0.0, 0.03] }
        - { shape: { box: { size: [0.012, 0.008, 0.035] } }, position: [0.036, 0.0, 0.032] }
    mass: 0.22
    friction: 0.45
    reflectivity: 0.12
    colour: [40, 60, 150]
  - name: coffee_filters_small
    shape: { box: { size: [0.02, 0.07, 0.05] } }
    mass: 0.04
    friction: 0.6
    reflectivity: 0.75
    colour: [220, 60, 50]
  - name: paper_towel
    # The roll lies on its side: a 0.28 m long cylinder with its axis along x.
    shape:
      compound:
        - { shape: { cylinder: { radius: 0.035, height: 0.28 } }, position: [0.0, 0.0, 0.035], rpy_deg: [0.0, 90.0, 0.0] }
    mass: 0.12
    friction: 0.7
    reflectivity: 0.85
    colour: [245, 245, 250]
  - name: coffee_filters_big
    shape: { box: { size: [0.04, 0.20, 0.08] } }
    mass: 0.10
    friction: 0.6
    reflectivity: 0.75
    colour: [220, 70, 60]
  - name: assam_tea_box
    shape: { box: { size: [0.07, 0.17, 0.10] } }
    mass: 0.15
    friction: 0.55
    reflectivity: 0.5
    colour: [150, 40, 50]
  - name: can_of_peas
    # Upright can: 7 cm diameter, 11 cm tall.
    shape: { cylinder: { radius: 0.035, height: 0.11 } }
    mass: 0.45
    friction: 0.35
    reflectivity: 0.65
    colour: [170, 175, 180]
  - name: soup_box
    shape: { box: { size: [0.11, 0.07, 0.07] } }
    mass: 0.09
    friction: 0.55
    reflectivity: 0.6
    colour: [230, 180, 40]
  - name: green_teapot
    # Body, lid, knob, spout and handle; 22 cm across spout to handle, 17 cm tall, 12 cm deep.
    shape:
      compound:
        - { shape: { cylinder: { radius: 0.06, height: 0.12 } }, position: [0.0, 0.0, 0.06] }
        - { shape: { cylinder: { radius: 0.035, height: 0.025 } }, position: [0.0, 0.0, 0.1325] }
        - { shape: { sphere: { radius: 0.012 } }, position: [0.0, 0.0, 0.155] }
        - { shape: { box: { size: [0.075, 0.02, 0.02] } }, position: [0.085, 0.0, 0.085], rpy_deg: [0.0, -35.0, 0.0] }
        - { shape: { box: { size: [0.02, 0.015, 0.08] } }, position: [-0.075, 0.0, 0.07] }
    mass: 0.9
    friction: 0.4
    reflectivity: 0.3
    colour: [60, 140, 70]
  - name: peppermint_tea_box
    shape: { box: { size: [0.16, 0.06, 0.07] } }
    mass: 0.05
    friction: 0.55
    reflectivity: 0.6
    colour: [90, 190, 120]
  - name: shower_gel
    # The flat, slippery bottle standing up: 8 cm wide, 3 cm thick, 17 cm tall.
    shape: { box: { size: [0.08, 0.03, 0.17] } }
    mass: 0.28
    friction: 0.12
    reflectivity: 0.7
    colour: [30, 80, 170]
  - name: iced_tea
    # Tall 1 l carton.
    shape: { box: { size: [0.10, 0.10, 0.27] } }
    mass: 1.05
    friction: 0.5
    reflectivity: 0.55
    colour: [240, 200, 60]
  - name: cookies
    shape: { box: { size: [0.22, 0.07, 0.04] } }
    mass: 0.2
    friction: 0.55
    reflectivity: 0.6
    colour: [200, 60, 40]
  - name: paper_cup
    shape: { cylinder: { radius: 0.03, height: 0.06 } }
    mass: 0.012
    friction: 0.5
    reflectivity: 0.85
    colour: [250, 250, 245]
