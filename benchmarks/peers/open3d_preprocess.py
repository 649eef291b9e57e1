"""The preprocessing job through Open3D's own functions: statistical outlier removal, then
normals from the k nearest neighbours oriented towards the sensor. Run with /usr/bin/python3
(Debian's python3-open3d); OMP_NUM_THREADS caps Open3D's threads.
Usage: open3d_preprocess.py IN.pcd OUT.pcd MEAN_K STDDEV_MUL NORMAL_K VX VY VZ"""
import sys

import numpy as np
import open3d as o3d

src, dst, mean_k, mul, normal_k = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
viewpoint = np.array([float(v) for v in sys.argv[6:9]])
cloud = o3d.io.read_point_cloud(src)
kept, _ = cloud.remove_statistical_outlier(nb_neighbors=mean_k, std_ratio=mul)
kept.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(knn=normal_k), fast_normal_computation=False)
kept.orient_normals_towards_camera_location(viewpoint)
o3d.io.write_point_cloud(dst, kept, write_ascii=False, compressed=True)
print(len(kept.points))
