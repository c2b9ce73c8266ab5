%YAML:1.0
---
fabmark_rig_version: 2
square_size: 20.
stereo_reprojection_error: 5.4759983380546190e-02
rgb_reprojection_error: 6.0171697441309770e-02
ir_left:
   image_size: [ 1280, 960 ]
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 1.8001252667580659e+03, 0., 6.3892227286803484e+02, 0.,
          1.8002214689848367e+03, 4.7971743221055465e+02, 0., 0., 1. ]
   distortion_coefficients: !!opencv-matrix
      rows: 5
      cols: 1
      dt: d
      data: [ -7.9490736796131570e-02, 4.1810283440461705e-02,
          1.4532554045844021e-05, -1.1841488724688133e-04,
          7.6877828925318914e-02 ]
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
   reprojection_error: 5.6927310289300627e-02
   views_used: 12
   pose_calibrated: 1
ir_right:
   image_size: [ 1280, 960 ]
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 1.8001464042544574e+03, 0., 6.4051669968653482e+02, 0.,
          1.8001494595783370e+03, 4.7775352615565953e+02, 0., 0., 1. ]
   distortion_coefficients: !!opencv-matrix
      rows: 5
      cols: 1
      dt: d
      data: [ -7.9921671983580952e-02, 4.0201339351240609e-02,
          -2.5678277417573546e-05, -7.0765886787686635e-05,
          8.7795050277798825e-02 ]
   R: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 9.2002887674233069e-01, -4.4174347751537840e-05,
          3.9185056336424068e-01, -6.3603105066124076e-05,
          9.9999996363780685e-01, 2.6206684143821753e-04,
          -3.9185056069232649e-01, -2.6603197431162673e-04,
          9.2002884047843692e-01 ]
   T: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ -1.9596382326105658e+02, -1.8086454574603929e-03,
          4.0028672785000452e+01 ]
   reprojection_error: 5.2568925389950234e-02
   views_used: 12
   pose_calibrated: 1
rgb:
   image_size: [ 1280, 960 ]
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 3.5998814167150877e+03, 0., 6.3853869411473386e+02, 0.,
          3.6000107225870984e+03, 4.8029842451770952e+02, 0., 0., 1. ]
   distortion_coefficients: !!opencv-matrix
      rows: 5
      cols: 1
      dt: d
      data: [ 1.2314867868842666e-02, -7.7761073292790317e-01,
          7.7415032473483785e-05, -1.0932379656333200e-04,
          1.5820456165136465e+01 ]
   R: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 9.7981165848885121e-01, 1.7686094765116811e-05,
          1.9992276902976552e-01, 2.9653666148347666e-02,
          9.8892571913420024e-01, -1.4541864433031643e-01,
          -1.9771134002198579e-01, 1.4841132612474953e-01,
          9.6896042452961084e-01 ]
   T: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ -9.9865009345362751e+01, 7.2551378212900502e+01,
          5.1554073388499023e+02 ]
   reprojection_error: 6.0171697441309770e-02
   views_used: 11
   pose_calibrated: 1
projector:
   model: coaxial
   image_size: [ 1280, 800 ]
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 3.2002036398644627e+03, 0., 6.3949772759444977e+02, 0.,
          3.2002975691809420e+03, 3.9965663337529560e+02, 0., 0., 1. ]
   reprojection_error: 3.6099731805594798e-01
   pixel_map: "virtual-rig-9e8e743054404575.pixel_map.bin"
radiometry:
   V: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 6.6421568393707275e-01, 4.9509804695844650e-02,
          1.6666667535901070e-02, 4.1666667908430099e-02,
          7.0588237047195435e-01, 5.7843137532472610e-02,
          8.3333337679505348e-03, 4.1666667908430099e-02,
          6.4754903316497803e-01 ]
   E: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ 2.8431372717022896e-02, 2.8431372717022896e-02,
          3.2352942973375320e-02 ]
   reference_distance_mm: 9.9901589453733948e+02
   colour_mixing: "virtual-rig-9e8e743054404575.colour_mixing.bin"
   gamma: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ 2.1999902613248334e+00, 2.2000296284722802e+00,
          2.2000023412495033e+00 ]
virtual:
   ir_left:
      image_size: [ 1280, 960 ]
      camera_matrix: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 1800., 0., 6.3950000000000000e+02, 0., 1800.,
             4.7950000000000000e+02, 0., 0., 1. ]
      distortion_coefficients: !!opencv-matrix
         rows: 5
         cols: 1
         dt: d
         data: [ -8.0000000000000002e-02, 5.0000000000000003e-02, 0., 0.,
             0. ]
   ir_right:
      image_size: [ 1280, 960 ]
      camera_matrix: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 1800., 0., 641., 0., 1800., 478., 0., 0., 1. ]
      distortion_coefficients: !!opencv-matrix
         rows: 5
         cols: 1
         dt: d
         data: [ -8.0000000000000002e-02, 5.0000000000000003e-02, 0., 0.,
             0. ]
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 9.1999999999999993e-01, 0., 3.9191835884530851e-01, 0.,
             1., 0., -3.9191835884530851e-01, 0., 9.1999999999999993e-01 ]
      T: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ -1.9595917942265424e+02, 0., 40. ]
   rgb:
      image_size: [ 1280, 960 ]
      camera_matrix: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 3600., 0., 6.3950000000000000e+02, 0., 3600.,
             4.7950000000000000e+02, 0., 0., 1. ]
      distortion_coefficients: !!opencv-matrix
         rows: 5
         cols: 1
         dt: d
         data: [ 0., 0., 0., 0., 0. ]
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 9.7979589711327120e-01, 0., 2.0000000000000001e-01,
             2.9668090586048936e-02, 9.8893635286829762e-01,
             -1.4534336715697804e-01, -1.9778727057365952e-01,
             1.4834045293024467e-01, 9.6895578104652025e-01 ]
      T: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ -100., 7.2671683578489038e+01, 5.1552210947673996e+02 ]
   projector:
      image_size: [ 1280, 800 ]
      camera_matrix: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 3200., 0., 6.3950000000000000e+02, 0., 3200.,
             3.9950000000000000e+02, 0., 0., 1. ]
   ir_sources:
      -
         position: !!opencv-matrix
            rows: 3
            cols: 1
            dt: d
            data: [ -1.5696938456699067e+02, -150.,
                1.8989794855663561e+01 ]
         intensity: 4.5000000000000001e-01
      -
         position: !!opencv-matrix
            rows: 3
            cols: 1
            dt: d
            data: [ 3.3292856398964494e+02, -150.,
                1.1898979485566356e+02 ]
         intensity: 4.5000000000000001e-01
   ir_ambient: 2.9999999999999999e-02
   ir_background: 2.0000000000000000e-02
   ir_exposure_gain: 1.
   frame_rate_hz: 60.
   working_centre: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ 0., 0., 500. ]
   ir_sensor:
      bits: 8
      read_noise: 8.0000000000000004e-01
      shot_noise: 4.0000000000000001e-02
      blur_sigma_px: 5.9999999999999998e-01
   rgb_sensor:
      bits: 8
      read_noise: 5.9999999999999998e-01
      shot_noise: 2.9999999999999999e-02
      blur_sigma_px: 5.0000000000000000e-01
   radiometry:
      V: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 8.0000000000000004e-01, 5.9999999999999998e-02,
             2.0000000000000000e-02, 5.0000000000000003e-02,
             8.4999999999999998e-01, 7.0000000000000007e-02,
             1.0000000000000000e-02, 5.0000000000000003e-02,
             7.8000000000000003e-01 ]
      E: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 2.9999999999999999e-02, 2.9999999999999999e-02,
             3.5000000000000003e-02 ]
      reference_distance_mm: 1000.
      projector_psf_sigma_px: 6.9999999999999996e-01
      projector_gamma: 2.2000000000000002e+00
      projector_black: 3.0000000000000001e-03
      projector_aperture_mm: 10.
      projector_focus_mm: 0.
      ambient_sky_fraction: 5.0000000000000000e-01
   vignetting:
      projector: 1.
      rgb: 1.
      ir: 1.
   gloss:
      fresnel_f0: 3.5000000000000003e-02
      exponent: 20.
   print:
      dot_gain: 1.2000000000000000e-01
      ink_density_rgb: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 9.7999999999999998e-01, 1., 1.0400000000000000e+00 ]
      edge_blur_s: 1.0000000000000000e-02
   ir_exposure_ms: 2.
