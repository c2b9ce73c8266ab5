%YAML:1.0
---
fabmark_rig_version: 2
square_size: 25.
stereo_reprojection_error: 5.7779142694463481e-01
rgb_reprojection_error: 0.
ir_left:
   image_size: [ 640, 480 ]
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 5.3854533950982352e+02, 0., 3.3718295043449217e+02, 0.,
          5.3869518468518208e+02, 2.3637900261371149e+02, 0., 0., 1. ]
   distortion_coefficients: !!opencv-matrix
      rows: 5
      cols: 1
      dt: d
      data: [ -2.6758257086119475e-01, 3.3096798942358001e-02,
          2.3821145379250880e-03, -1.3114495236552449e-03,
          6.3177271188558176e-02 ]
   R: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
   T: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ 0., 0., 0. ]
   reprojection_error: 5.1934787660630033e-01
   views_used: 6
   pose_calibrated: 1
ir_right:
   image_size: [ 640, 480 ]
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 5.4200826404989914e+02, 0., 3.2476406446591210e+02, 0.,
          5.4144888766664985e+02, 2.4722512246094121e+02, 0., 0., 1. ]
   distortion_coefficients: !!opencv-matrix
      rows: 5
      cols: 1
      dt: d
      data: [ -2.7328497701755566e-01, 7.5223382801136468e-02,
          -1.0785478975050730e-04, 6.6952440936844779e-04,
          2.2622256706130883e-02 ]
   R: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 9.9999311013831038e-01, 3.6563302488444556e-03,
          6.4103433638345252e-04, -3.6568078244064075e-03,
          9.9999303602452960e-01, 7.4542536782878758e-04,
          -6.3830435091540927e-04, -7.4776437132810492e-04,
          9.9999951670788356e-01 ]
   T: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ -8.3656598436810910e+01, 1.0437532761665040e+00,
          2.8368141585742646e-01 ]
   reprojection_error: 5.9697137148456603e-01
   views_used: 6
   pose_calibrated: 1
