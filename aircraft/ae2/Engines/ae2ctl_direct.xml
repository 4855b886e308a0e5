<?xml version="1.0"?>
<direct name="ae2ctl direct" />
