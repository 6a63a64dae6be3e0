# graspflow synth --scene spread_garments (docs/garments.md)
kind: spread_garments
seed: 3
per_category: 1
width: 1280
height: 1024
cm_per_px: 0.09
